// Device URIs: any string gives a URI of a known scheme or std::invalid_argument.
#include <stdexcept>

#include "kinedex/drivers/usb_ids.hpp"
#include "tests/fuzz/fuzz.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    using namespace kinedex;
    try {
        const drivers::DeviceUri u = drivers::parse_device_uri(std::string(fuzz::text_of(data, size)));
        if (u.scheme != "hid" && u.scheme != "usb" && u.scheme != "file" && u.scheme != "sim")
            fuzz::property_failed("an unknown scheme accepted");
    } catch (const std::invalid_argument&) {
    }
    return 0;
}
