# Signal-processing stages (daemon/stages): golden vectors, truth recovery on
# the observer model, and adversarial-input properties.
fovea_gtest(test_stages_filters
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/one_euro_test.cpp ${CMAKE_CURRENT_LIST_DIR}/filters_test.cpp
  LIBS fovea_stages fovea_observer)
fovea_gtest(test_stages_events
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/event_detector_test.cpp ${CMAKE_CURRENT_LIST_DIR}/event_detector_pso_test.cpp
  LIBS fovea_stages fovea_observer)
fovea_gtest(test_stages_vergence
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/vergence_test.cpp
  LIBS fovea_stages)
fovea_gtest(test_stages_calibration
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/calibration_test.cpp
  LIBS fovea_stages fovea_observer)
fovea_gtest(test_stages_metrics
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/metrics_test.cpp
  LIBS fovea_stages fovea_observer)
fovea_gtest(test_stages_stability
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/stability_test.cpp
  LIBS fovea_stages)
target_include_directories(test_stages_stability PRIVATE ${PROJECT_SOURCE_DIR}/bench)
fovea_gtest(test_stages_events_andersson
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/event_detector_andersson_test.cpp
  LIBS fovea_stages)
target_include_directories(test_stages_events_andersson PRIVATE ${PROJECT_SOURCE_DIR}/bench)
fovea_gtest(test_stages_predict
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/gaze_predictor_test.cpp
  LIBS fovea_stages fovea_observer fovea_client)
# The stage headers are included by their own names (fovea_stages exports daemon/).
foreach(_t test_stages_filters test_stages_events test_stages_vergence test_stages_calibration
           test_stages_metrics test_stages_stability test_stages_events_andersson test_stages_predict)
  target_include_directories(${_t} PRIVATE ${PROJECT_SOURCE_DIR}/daemon/stages)
endforeach()
