# The motion seat's drivers (docs/seat.md): one family, three transports.
# common/ holds what they share (axis limits, the state record, scaling);
# each transport folder is a pure codec + transport + state machine.
add_subdirectory(common)
add_subdirectory(serial)
add_subdirectory(modbus)
add_subdirectory(canopen)
