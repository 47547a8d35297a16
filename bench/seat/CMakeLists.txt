# fovea bench seat: the motion seat's command latency, envelope tracking and
# watchdog (kill -9 of the controller -> moving toward neutral), plus the
# washout filter's response to the reference manoeuvre (--washout-csv, for
# scripts/plot_washout.py).
add_executable(fovea-bench-seat main.cpp washout_response.cpp)
target_link_libraries(fovea-bench-seat PRIVATE fovea_bench_common fovea::client fovea_seat fovea::protocol
  fovea::foundation fmt::fmt CLI11::CLI11)
add_dependencies(fovea-bench-seat fovead)
