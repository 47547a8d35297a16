# Replay source: the codec rebuilds protocol records from an XDF recording
# (sessions/xdf + sessions/channels); the adaptor paces them into the daemon.
fovea_add_driver(xdf_replay CODEC codec.cpp ADAPTOR xdf_replay.cpp)
target_link_libraries(fovea_codec_xdf_replay PUBLIC fovea::xdf fovea::session_channels)
