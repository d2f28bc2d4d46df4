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
