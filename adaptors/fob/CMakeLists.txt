# Pure codec (shared with sim/) and the adaptor (transport + state machine).
fovea_add_driver(fob CODEC codec.cpp ADAPTOR fob.cpp)
