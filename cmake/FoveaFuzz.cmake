# FOVEA_FUZZ=ON (make fuzz): every target is built by clang with the
# libFuzzer hooks and ASan + UBSan, so the fuzz/ targets see coverage and
# memory errors in the code they call. Included before any folder: the flags
# must reach every library, not only fuzz/.
option(FOVEA_FUZZ "Build the libFuzzer targets in fuzz/ (clang only; make fuzz)" OFF)
if(FOVEA_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang" OR NOT CMAKE_C_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "FOVEA_FUZZ needs clang (libFuzzer): cmake -DCMAKE_C_COMPILER=clang "
                        "-DCMAKE_CXX_COMPILER=clang++ ..., or `make fuzz`")
  endif()
  # -fno-sanitize-recover: undefined behaviour stops the run like a crash,
  # so the fuzzer keeps the input that caused it.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all
                      -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
  # CMAKE_BUILD_TYPE=Fuzz (make fuzz): -O1 with line tables, what libFuzzer
  # suggests; about half the compile time of -O2 -g, and stacks still name lines.
  set(CMAKE_C_FLAGS_FUZZ "-O1 -gline-tables-only")
  set(CMAKE_CXX_FLAGS_FUZZ "-O1 -gline-tables-only")
endif()
