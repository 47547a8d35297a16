# Sessions: what outlives a live stream. xdf/ is the pure XDF 1.0 codec
# (LabRecorder's file format); the recorder, replay and LSL outlets build on it.
add_subdirectory(xdf)
