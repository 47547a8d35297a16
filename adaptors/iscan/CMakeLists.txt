# Pure codec (shared with sim/) and the adaptor (transport + state machine).
fovea_add_driver(iscan CODEC codec.cpp ADAPTOR iscan.cpp)
