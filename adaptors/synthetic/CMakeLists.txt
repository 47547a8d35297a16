add_library(fovea_adaptor_synthetic STATIC synthetic.cpp)
target_include_directories(fovea_adaptor_synthetic PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(fovea_adaptor_synthetic PUBLIC fovea::adaptor_api PRIVATE fovea::observer)
