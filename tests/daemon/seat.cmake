# The seat's envelope, trajectory shaper and washout filter (daemon/seat).
fovea_gtest(test_seat_core
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/seat/envelope_test.cpp ${CMAKE_CURRENT_LIST_DIR}/seat/shaper_test.cpp
          ${CMAKE_CURRENT_LIST_DIR}/seat/washout_test.cpp
  LIBS fovea_seat)
