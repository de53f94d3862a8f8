#include "tests/live_fixtures.hpp"

#include <cstring>
#include <thread>

namespace kinedex::test {

sim::VmcFramePoses unity_t_pose() {
    sim::VmcFramePoses f;
    using B = HumanoidBone;
    auto at = [&f](B b, float x, float y, float z) { f.bones[static_cast<int>(b)].p = {x, y, z}; };
    at(B::hips, 0, 1.0f, 0);
    at(B::spine, 0, 0.1f, 0);
    at(B::chest, 0, 0.15f, 0);
    at(B::upper_chest, 0, 0.15f, 0);
    at(B::neck, 0, 0.1f, 0);
    at(B::head, 0, 0.1f, 0);
    for (float side : {-1.0f, 1.0f}) {  // left, then right
        const bool left = side < 0;
        at(left ? B::left_upper_leg : B::right_upper_leg, side * 0.1f, -0.05f, 0);
        at(left ? B::left_lower_leg : B::right_lower_leg, 0, -0.43f, 0);
        at(left ? B::left_foot : B::right_foot, 0, -0.42f, 0);
        at(left ? B::left_toes : B::right_toes, 0, -0.06f, 0.12f);
        at(left ? B::left_shoulder : B::right_shoulder, side * 0.03f, 0.1f, 0);
        at(left ? B::left_upper_arm : B::right_upper_arm, side * 0.12f, 0, 0);
        at(left ? B::left_lower_arm : B::right_lower_arm, side * 0.28f, 0, 0);
        at(left ? B::left_hand : B::right_hand, side * 0.25f, 0, 0);
        at(left ? B::left_middle_proximal : B::right_middle_proximal, side * 0.09f, 0, 0);
    }
    return f;
}

std::vector<stream::SkeletonFrame> capture(stream::Source& source, std::size_t count,
                                           std::chrono::milliseconds patience) {
    CapturePort port;
    std::stop_source stop;
    std::jthread runner([&] { source.run(port, stop.get_token()); });
    for (auto until = std::chrono::steady_clock::now() + patience;
         port.size() < count && std::chrono::steady_clock::now() < until;)
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
    stop.request_stop();
    runner.join();
    return port.frames();
}

void EventLog::attach(stream::Source& source) {
    source.on_event([this](const stream::SourceEvent& e) {
        std::lock_guard lock(mutex);
        events.push_back(e);
    });
}

std::vector<std::string> EventLog::kinds() const {
    std::lock_guard lock(mutex);
    std::vector<std::string> out;
    for (const auto& e : events) out.push_back(e.kind);
    return out;
}

int EventLog::count(const std::string& kind) const {
    std::lock_guard lock(mutex);
    int n = 0;
    for (const auto& e : events) n += e.kind == kind;
    return n;
}

std::string EventLog::detail_of(const std::string& kind) const {
    std::lock_guard lock(mutex);
    std::string out;
    for (const auto& e : events)
        if (e.kind == kind) out = e.detail;
    return out;
}

namespace {

void put_padded(std::vector<std::uint8_t>& out, const std::string& s) {
    out.insert(out.end(), s.begin(), s.end());
    out.push_back(0);
    while (out.size() % 4) out.push_back(0);
}
void put_be32(std::vector<std::uint8_t>& out, std::uint32_t v) {
    for (int shift = 24; shift >= 0; shift -= 8) out.push_back(static_cast<std::uint8_t>(v >> shift));
}

}  // namespace

std::vector<std::uint8_t> osc_message(const std::string& address, const std::vector<OscArgument>& arguments) {
    std::vector<std::uint8_t> out;
    put_padded(out, address);
    std::string tags = ",";
    for (const auto& a : arguments)
        tags += std::holds_alternative<float>(a) ? 'f' : std::holds_alternative<std::int32_t>(a) ? 'i' : 's';
    put_padded(out, tags);
    for (const auto& a : arguments) {
        if (const float* f = std::get_if<float>(&a)) {
            std::uint32_t bits = 0;
            std::memcpy(&bits, f, 4);
            put_be32(out, bits);
        } else if (const std::int32_t* i = std::get_if<std::int32_t>(&a)) {
            put_be32(out, static_cast<std::uint32_t>(*i));
        } else {
            put_padded(out, std::get<std::string>(a));
        }
    }
    return out;
}

std::vector<std::uint8_t> osc_bundle(const std::vector<std::vector<std::uint8_t>>& elements) {
    std::vector<std::uint8_t> out;
    put_padded(out, "#bundle");
    put_be32(out, 0);
    put_be32(out, 1);  // the time tag "immediately"
    for (const auto& e : elements) {
        put_be32(out, static_cast<std::uint32_t>(e.size()));
        out.insert(out.end(), e.begin(), e.end());
    }
    return out;
}

std::vector<std::uint8_t> vmc_bone(const std::string& name, const UnityPose& pose) {
    return osc_message("/VMC/Ext/Bone/Pos",
                       {name, pose.p[0], pose.p[1], pose.p[2], pose.q[0], pose.q[1], pose.q[2], pose.q[3]});
}

std::int64_t counter(const stream::Source& source, const std::string& name) {
    for (const auto& [n, v] : source.counters())
        if (n == name) return v;
    return -1;
}

}  // namespace kinedex::test
