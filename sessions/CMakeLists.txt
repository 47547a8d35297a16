# Sessions: what outlives a live stream. xdf/ is the pure XDF 1.0 codec
# (LabRecorder's file format); channels/ maps protocol records to XDF/LSL
# channels; record/ is `fovea record`, replay/ the configuration of `fovea replay`
# (its source is the adaptors/xdf_replay driver), lsl/ the LSL outlets.
add_subdirectory(xdf)
add_subdirectory(channels)
add_subdirectory(record)
add_subdirectory(replay)
add_subdirectory(lsl)
