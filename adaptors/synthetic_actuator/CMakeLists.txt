# A simulated actuator (limits, rate limit) for the command path's tests.
fovea_add_driver(synthetic_actuator ADAPTOR synthetic_actuator.cpp plant.cpp)
