# CANopen CiA 402 seats: one drive per axis on a CAN bus (docs/seat.md).
# The bus is a seam (can_bus.h): SocketCAN CAN_RAW for real use, a Unix
# SOCK_SEQPACKET bus for tests and the emulator (this kernel has no CAN).
fovea_add_driver(seat_canopen CODEC codec.cpp ADAPTOR seat_canopen.cpp)
target_link_libraries(fovea_codec_seat_canopen PUBLIC fovea::seat_common)
add_library(fovea_seat_can_bus STATIC can_bus.cpp candump_log.cpp)
add_library(fovea::seat_can_bus ALIAS fovea_seat_can_bus)
target_link_libraries(fovea_seat_can_bus PUBLIC fovea::codec_seat_canopen fovea::adaptor_api fovea::transport)
target_link_libraries(fovea_adaptor_seat_canopen PUBLIC fovea::seat_can_bus)
