# Pure codec (shared with sim/) and the adaptor (transport + state machine).
fovea_add_driver(mouse CODEC codec.cpp ADAPTOR mouse.cpp)
