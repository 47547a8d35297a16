# Pure codec (shared with sim/) and the adaptor (transport + state machine).
pkg_check_modules(HIDAPI REQUIRED IMPORTED_TARGET hidapi-hidraw)
fovea_add_driver(hid CODEC codec.cpp ADAPTOR hid.cpp hidraw_device.cpp hid_log.cpp LIBS PkgConfig::HIDAPI)
