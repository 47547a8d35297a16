# `fovea replay`: the replay daemon's configuration (the source is adaptors/xdf_replay).
add_library(fovea_replay_config STATIC replay_config.cpp)
add_library(fovea::replay_config ALIAS fovea_replay_config)
target_link_libraries(fovea_replay_config PUBLIC fovea::xdf PRIVATE tomlplusplus::tomlplusplus)
