# The skeleton driver: copy this folder to start a new one (docs/drivers.md).
# Pure codec (shared with sim/ and tests) and the adaptor (transport + state machine).
fovea_add_driver(skeleton CODEC codec.cpp ADAPTOR skeleton.cpp)
