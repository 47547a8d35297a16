# The artificial gaze path (seed 000) from the observer model (observer/,
# added from the top level before the adaptors: the emulators use it too).
fovea_add_driver(synthetic ADAPTOR synthetic.cpp LIBS fovea::observer)
