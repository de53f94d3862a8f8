// The device protocol's stream decoder: any bytes, fed in pieces, give messages whose
// payloads lie inside the decoder's buffer and decode or are refused; never a crash.
#include <string>

#include "kinedex/firmware_host/protocol.hpp"
#include "tests/fuzz/fuzz.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    using namespace kinedex;
    proto::StreamDecoder decoder(1024);
    proto::DeviceFrame frame;
    std::string error;
    std::size_t at = 0;
    while (at < size) {
        const std::size_t piece = std::min<std::size_t>(size - at, 1 + data[at] % 97);  // the input chooses its pieces
        if (!decoder.feed({data + at, piece})) decoder.clear();
        at += piece;
        proto::Message m;
        while (decoder.next(m)) {
            if (m.payload.size() > proto::kMaxPayload)
                fuzz::property_failed("a payload longer than the protocol allows");
            switch (m.type) {
                case proto::MessageType::hello:
                    proto::decode_hello(m.payload, error);
                    break;
                case proto::MessageType::descriptor:
                    proto::decode_descriptor(m.payload, error);
                    break;
                case proto::MessageType::frame:
                    proto::decode_frame(m.payload, 24, frame, error);
                    break;
                default:
                    break;
            }
        }
    }
    return 0;
}
