// Axis Neuron's BVH broadcast, any bytes in input-chosen pieces (a TCP stream) and as one
// datagram: every frame delivered has the skeleton's channel count of finite values, and
// what is held while a frame is incomplete stays bounded; never a crash.
#include <cmath>

#include "kinedex/drivers/axis_decoder.hpp"
#include "tests/fuzz/fuzz.hpp"

namespace {

// A root with position and rotation, and two joints with rotations (12 channels): the
// layouts are 12 (the file's), 18 (with displacement) and 12 (without).
kinedex::Skeleton skeleton() {
    using namespace kinedex;
    Skeleton sk;
    int c = 0;
    for (int i = 0; i < 3; ++i) {
        SkeletonNode n;
        n.name = i == 0 ? "root" : i == 1 ? "spine" : "head";
        n.parent = i - 1;
        n.first_channel = c;
        if (i == 0) n.translation = {c, c + 1, c + 2}, c += 3;
        for (Axis a : {Axis::y, Axis::x, Axis::z}) n.rotation.push_back({a, c++});
        n.channel_count = c - n.first_channel;
        sk.nodes.push_back(n);
    }
    sk.channel_count = c;
    return sk;
}

struct Check final : kinedex::drivers::AxisDecoder::Listener {
    void frame(const float* channels, std::int64_t) override {
        for (int c = 0; c < 12; ++c)
            if (!std::isfinite(channels[c])) kinedex::fuzz::property_failed("a channel that is not finite");
    }
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    static const kinedex::Skeleton sk = skeleton();
    Check check;
    kinedex::drivers::AxisDecoder stream(sk, {}, check);
    for (std::size_t at = 0; at < size;) {
        const std::size_t piece = std::min<std::size_t>(size - at, 1 + data[at] % 61);
        stream.feed({data + at, piece});
        at += piece;
    }
    kinedex::drivers::AxisDecoder datagram(sk, {}, check);
    datagram.feed({data, size});
    datagram.end_of_datagram();
    return 0;
}
