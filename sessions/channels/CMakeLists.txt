# Records as channels (shared by the recorder, replay and the LSL outlets) and
# a Fovea stream's XDF/LSL metadata. Depends on the protocol and the XDF codec.
add_library(fovea_session_channels STATIC record_channels.cpp stream_meta.cpp)
add_library(fovea::session_channels ALIAS fovea_session_channels)
target_link_libraries(fovea_session_channels PUBLIC fovea::protocol fovea::xdf nlohmann_json::nlohmann_json)
