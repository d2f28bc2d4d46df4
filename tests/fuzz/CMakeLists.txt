# libFuzzer targets (configure with -DCMAKE_CXX_COMPILER=clang++ -DICV_FUZZ=ON; `make fuzz` does).
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "ICV_FUZZ needs clang: configure with -DCMAKE_CXX_COMPILER=clang++")
endif()

set(ICV_FUZZ_FLAGS -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
# The library under test gets coverage instrumentation too, else libFuzzer only sees the harness.
target_compile_options(icv_hardware PRIVATE -fsanitize=fuzzer-no-link,address,undefined
  -fno-sanitize-recover=undefined -fno-omit-frame-pointer)

add_executable(fuzz_yarp fuzz_yarp.cpp)
target_compile_options(fuzz_yarp PRIVATE ${ICV_FUZZ_FLAGS})
target_link_options(fuzz_yarp PRIVATE ${ICV_FUZZ_FLAGS})
target_link_libraries(fuzz_yarp PRIVATE icv_hardware)

# The JSON readers of every format (fuzz_json.cpp; the format comes from $ICV_FUZZ_FORMAT). The
# suite and --against readers and the plugin toolchain's are compiled in from their sources, so that
# the fuzzer needs neither the bench nor the pipeline libraries.
foreach(lib icv_base cgpip icv_geometry icv_localisation icv_sim)
  target_compile_options(${lib} PRIVATE -fsanitize=fuzzer-no-link,address,undefined
    -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
endforeach()
add_executable(fuzz_json fuzz_json.cpp
  ${PROJECT_SOURCE_DIR}/tools/bench/suite_file.cpp
  ${PROJECT_SOURCE_DIR}/tools/bench/gates.cpp
  ${PROJECT_SOURCE_DIR}/tools/bench/svg.cpp
  ${PROJECT_SOURCE_DIR}/runtime/pipeline/src/plugin_toolchain.cpp)
target_compile_options(fuzz_json PRIVATE ${ICV_FUZZ_FLAGS})
target_link_options(fuzz_json PRIVATE ${ICV_FUZZ_FLAGS})
target_include_directories(fuzz_json PRIVATE ${PROJECT_SOURCE_DIR}/tools ${PROJECT_SOURCE_DIR}/runtime/pipeline/include)
target_link_libraries(fuzz_json PRIVATE cgpip icv_localisation icv_sim)
target_compile_definitions(fuzz_json PRIVATE ICV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
