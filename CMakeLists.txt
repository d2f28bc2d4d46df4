cmake_minimum_required(VERSION 3.22)
project(icvision VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

option(ICV_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(ICV_BUILD_TESTS "Build the tests" ON)
option(ICV_BUILD_BENCH "Build the benchmarks" ON)
option(ICV_FUZZ "Build the libFuzzer targets (clang)" OFF)

# ccache, when installed (make deps installs it): a clean clone rebuilds in minutes what an earlier
# build of the same sources compiled already. Paths under the source folder are hashed relative to
# it, so clones in other folders share the cache. The test programs bypass it (tests/CMakeLists.txt:
# precompiled headers instead).
option(ICV_CCACHE "Compile through ccache when it is installed" ON)
if(ICV_CCACHE)
  find_program(ICV_CCACHE_PROGRAM ccache)
  if(ICV_CCACHE_PROGRAM)
    set(ICV_LAUNCHER ${CMAKE_COMMAND} -E env CCACHE_BASEDIR=${PROJECT_SOURCE_DIR} CCACHE_NOHASHDIR=1
                     ${ICV_CCACHE_PROGRAM})
    set(CMAKE_CXX_COMPILER_LAUNCHER ${ICV_LAUNCHER})
  endif()
endif()

add_compile_options(-Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion)
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  # GCC 12 reports false -Wrestrict positives inside std::string concatenation (GCC PR 105651).
  add_compile_options(-Wno-restrict)
endif()
if(ICV_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs ml videoio)
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(TBB REQUIRED)
find_package(Threads REQUIRED)
# Optional: cgpip-evolve --mpi and cgpip-bench suite --mpi (issue 16). Without it they say so.
option(ICV_MPI "Build the MPI ranks' process group when MPI is found" ON)
if(ICV_MPI)
  find_package(MPI COMPONENTS CXX)
endif()

# TBB's scalable allocator replaces malloc in the tools and benchmarks: the evaluator allocates and
# frees many frame-sized images a second, and glibc returns them to the OS and page-faults them in
# again (measured: 770 -> 1477 evaluations/s). Not under the sanitizers, which bring their own.
add_library(icv_fast_malloc INTERFACE)
if(NOT ICV_SANITIZE)
  target_link_options(icv_fast_malloc INTERFACE "LINKER:--no-as-needed")
  target_link_libraries(icv_fast_malloc INTERFACE TBB::tbbmalloc_proxy)
endif()

configure_file(cgpip/include/cgpip/version.hpp.in ${CMAKE_BINARY_DIR}/generated/cgpip/version.hpp @ONLY)

include(cmake/icv_library.cmake)
add_subdirectory(base)
add_subdirectory(cgpip)
add_subdirectory(hardware)
add_subdirectory(runtime)
add_subdirectory(codegen)
add_subdirectory(datasets)
add_subdirectory(mpi)
add_subdirectory(tools)
include(cmake/icvision-install.cmake)

if(ICV_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()

if(ICV_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
