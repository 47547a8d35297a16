# RS-232 seats: the SimTools/FlyPT output-string convention (docs/seat.md).
fovea_add_driver(seat_serial CODEC codec.cpp ADAPTOR seat_serial.cpp)
target_link_libraries(fovea_codec_seat_serial PUBLIC fovea::seat_common)
