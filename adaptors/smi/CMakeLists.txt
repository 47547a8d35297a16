# Pure codec (shared with sim/) and the adaptor (transport + state machine).
fovea_add_driver(smi CODEC codec.cpp ADAPTOR smi.cpp)
