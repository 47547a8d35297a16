# Modbus RTU and Modbus TCP seats through libmodbus: a configurable register
# map (AASD-15A-class servo drives, Festo valve terminals; docs/seat.md).
pkg_check_modules(MODBUS REQUIRED IMPORTED_TARGET GLOBAL libmodbus)
fovea_add_driver(seat_modbus CODEC codec.cpp ADAPTOR seat_modbus.cpp LIBS PkgConfig::MODBUS)
target_link_libraries(fovea_codec_seat_modbus PUBLIC fovea::seat_common)
