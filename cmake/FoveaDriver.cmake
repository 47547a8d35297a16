# fovea_add_driver(NAME [CODEC src...] ADAPTOR src... [LIBS lib...])
#
# One call per driver folder (adaptors/NAME/CMakeLists.txt). Builds
#   fovea_codec_NAME   (alias fovea::codec_NAME): the pure codec, shared with sim/
#   fovea_adaptor_NAME: transport + state machine, linked into fovea::adaptors
# and records the adaptor in FOVEA_DRIVER_TARGETS, so the driver table needs
# nothing but its line in adaptors/drivers.def.
function(fovea_add_driver name)
  cmake_parse_arguments(ARG "" "" "CODEC;ADAPTOR;LIBS" ${ARGN})
  set(_include ${CMAKE_CURRENT_SOURCE_DIR}/..) # drivers include "NAME/codec.h"
  set(_codec_link)
  if(ARG_CODEC)
    add_library(fovea_codec_${name} STATIC ${ARG_CODEC})
    add_library(fovea::codec_${name} ALIAS fovea_codec_${name})
    target_include_directories(fovea_codec_${name} PUBLIC ${_include})
    target_link_libraries(fovea_codec_${name} PUBLIC fovea::protocol fovea::foundation)
    set(_codec_link fovea::codec_${name})
  endif()
  add_library(fovea_adaptor_${name} STATIC ${ARG_ADAPTOR})
  target_include_directories(fovea_adaptor_${name} PUBLIC ${_include})
  target_link_libraries(fovea_adaptor_${name} PUBLIC fovea::transport ${_codec_link} PRIVATE ${ARG_LIBS})
  set_property(GLOBAL APPEND PROPERTY FOVEA_DRIVER_TARGETS fovea_adaptor_${name})
endfunction()
