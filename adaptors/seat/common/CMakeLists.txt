# What every seat driver shares: the pitch/roll axes (never wider than
# +-60 deg), degree <-> integer scaling and the seat.state record helpers.
add_library(fovea_seat_common STATIC seat_axes.cpp)
add_library(fovea::seat_common ALIAS fovea_seat_common)
target_include_directories(fovea_seat_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(fovea_seat_common PUBLIC fovea::adaptor_api)
