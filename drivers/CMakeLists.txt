# drivers: frame sources (file replay, devices over HID, USB or a simulated transport,
# VMC, Axis and Xsens MVN network senders). Uses stream and firmware_host, and core/offline
# for the file replay and the rig mapping of the network sources.
kinedex_library(kinedex_drivers drivers file_replay.cpp replay_triggers.cpp background.cpp run_jobs.cpp device_source.cpp usb_ids.cpp hid_transport.cpp usb_transport.cpp
  uri_options.cpp net.cpp sender_address.cpp osc_reader.cpp vmc_decoder.cpp vmc_source.cpp udp_sender_source.cpp axis_decoder.cpp axis_source.cpp xsens_decoder.cpp xsens_source.cpp
  rokoko_decoder.cpp rokoko_fast_reader.cpp json_number.cpp rokoko_json_faults.cpp rokoko_source.cpp natnet_decoder.cpp natnet_source.cpp open_source.cpp)
target_link_libraries(kinedex_drivers PUBLIC kinedex_stream kinedex_firmware_host kinedex_core_offline PRIVATE PkgConfig::LIBUSB PkgConfig::HIDAPI fmt::fmt simdjson::simdjson)
kinedex_headers(drivers)
