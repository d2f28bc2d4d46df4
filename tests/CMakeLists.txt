include(GoogleTest)

# Where the third-party reference data live; tests skip with a message when it is absent.
set(ICV_SHARED_DIR "${PROJECT_SOURCE_DIR}/../shared" CACHE PATH "The shared/ folder beside the project")

function(icv_add_test_dir dir name label)
  file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/*.cpp)
  if(NOT srcs)
    return()
  endif()
  add_executable(${name} ${srcs})
  target_link_libraries(${name} PRIVATE ${ARGN} GTest::gtest GTest::gtest_main TBB::tbb)
  # GCC 12 reports false -Wrestrict positives inside std::string concatenation.
  target_compile_options(${name} PRIVATE -Wno-restrict)
  target_compile_definitions(${name} PRIVATE
    ICV_SHARED_DIR="${ICV_SHARED_DIR}"
    ICV_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    ICV_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600 LABELS ${label})
endfunction()

icv_add_test_dir(cgpip test_cgpip unit cgpip)
icv_add_test_dir(tools test_tools e2e cgpip)

if(ICV_BUILD_BENCH)
  add_subdirectory(perf)
endif()

# The end-to-end tests run the built tools.
add_dependencies(test_tools cgpip-evolve cgpip-apply cgpip-score icv-make-demo)
