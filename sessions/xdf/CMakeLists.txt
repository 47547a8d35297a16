# The XDF 1.0 codec (https://github.com/sccn/xdf/wiki/Specifications), written
# byte for byte as LabRecorder writes it. Depends on the protocol only; expat
# parses the XML headers.
find_package(EXPAT REQUIRED)
add_library(fovea_xdf STATIC chunk.cpp encode.cpp stream_info.cpp xml.cpp writer.cpp source.cpp chunk_reader.cpp reader.cpp
            outline.cpp)
add_library(fovea::xdf ALIAS fovea_xdf)
target_include_directories(fovea_xdf PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(fovea_xdf PUBLIC fovea::protocol PRIVATE EXPAT::EXPAT)
