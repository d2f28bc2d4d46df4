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
  target_compile_definitions(${name} PRIVATE
    ICV_SHARED_DIR="${ICV_SHARED_DIR}"
    ICV_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    ICV_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support)
  # GoogleTest, nlohmann-json and OpenCV cost seconds of parsing in every test source: a header
  # precompiled once per test program, and -O1 for the tests' own code (glue around the libraries,
  # which stay -O3), build the tests about a third faster. ccache is bypassed here (it does not
  # cache precompiled headers).
  target_compile_options(${name} PRIVATE -O1)
  set_target_properties(${name} PROPERTIES CXX_COMPILER_LAUNCHER "")
  target_precompile_headers(${name} PRIVATE <gtest/gtest.h> <nlohmann/json.hpp> <opencv2/core.hpp>
                            <opencv2/imgproc.hpp> <filesystem> <string> <vector>)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600 LABELS ${label})
endfunction()

icv_add_test_dir(cgpip test_cgpip unit cgpip)
icv_add_test_dir(tools test_tools e2e cgpip)
# Every JSON reader on mutated documents (tests/json/json_mutator.hpp).
icv_add_test_dir(json test_json unit cgpip icv_bench icv_localisation icv_sim icv_pipeline)
icv_add_test_dir(base test_base unit icv_base)
# Rules of the code's shape that keep it readable (issue 18): function lengths.
# (icv_base only for the headers the tests' precompiled header takes.)
icv_add_test_dir(architecture test_architecture unit icv_base)
icv_add_test_dir(icimage test_icimage unit icv_runtime cgpip)
icv_add_test_dir(pipeline test_pipeline unit icv_pipeline cgpip)
# test_run_config compares build_pipeline's detection lines with icv-run's.
if(TARGET test_pipeline)
  add_dependencies(test_pipeline icv-run)
endif()
icv_add_test_dir(hardware test_hardware unit icv_hardware)
icv_add_test_dir(yarp test_yarp unit icv_hardware icv_world)
icv_add_test_dir(geometry test_geometry unit icv_geometry)
icv_add_test_dir(world test_world unit icv_world)
icv_add_test_dir(stereo test_stereo unit icv_stereo)
# icv-stereo end to end.
icv_add_test_dir(stereo_tool test_stereo_tool e2e icv_stereo)
if(TARGET test_stereo_tool)
  add_dependencies(test_stereo_tool icv-stereo)
endif()
icv_add_test_dir(saliency test_saliency unit icv_saliency)
icv_add_test_dir(localisation test_localisation e2e icv_localisation)
include(${CMAKE_CURRENT_SOURCE_DIR}/codegen/codegen_tests.cmake)
icv_add_test_dir(install test_install e2e cgpip)
if(TARGET test_install)
  target_compile_definitions(test_install PRIVATE ICV_CMAKE="${CMAKE_COMMAND}" ICV_BUILD_DIR="${CMAKE_BINARY_DIR}")
  add_dependencies(test_install cgpip-evolve cgpip-apply cgpip-score cgpip-prune cgpip-emit icv-run cgpip-bench icv_codegen icv-stereo)
endif()

if(ICV_BUILD_BENCH)
  add_subdirectory(perf)
endif()

# The end-to-end tests run the built tools.
add_dependencies(test_tools cgpip-evolve cgpip-apply cgpip-score icv-make-demo)

# icv-run end to end.
icv_add_test_dir(run test_run e2e cgpip icv_geometry icv_hardware)
if(TARGET test_run)
  add_dependencies(test_run icv-run icv-learn-loc cgpip-evolve cgpip-emit cgpip-apply icv-make-demo)
endif()

# cgpip-evolve --mpi and cgpip-bench suite --mpi under mpirun (issue 16): only when MPI was found.
if(MPI_CXX_FOUND AND MPIEXEC_EXECUTABLE)
  icv_add_test_dir(mpi test_mpi e2e cgpip)
  target_compile_definitions(test_mpi PRIVATE ICV_MPIEXEC="${MPIEXEC_EXECUTABLE}")
  add_dependencies(test_mpi cgpip-evolve cgpip-bench icv-make-demo)
endif()

# cgpip-bench: the library (reports) and the tool end to end.
icv_add_test_dir(bench test_bench e2e icv_bench)
if(TARGET test_bench)
  add_dependencies(test_bench cgpip-bench cgpip-evolve cgpip-emit icv-make-demo)
endif()

# icv-learn-loc: the library, and the tool end to end on real rows (hence e2e).
if(TARGET test_localisation)
  add_dependencies(test_localisation icv-learn-loc)
endif()

# icv-sim: the simulator library (unit), and the tool end to end with icv-run and icv-learn-loc.
icv_add_test_dir(sim test_sim unit icv_sim)
icv_add_test_dir(sim/e2e test_sim_tool e2e icv_sim)
if(TARGET test_sim_tool)
  target_include_directories(test_sim_tool PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/sim)
  add_dependencies(test_sim_tool icv-sim icv-run icv-learn-loc)
endif()

# icv-saliency end to end.
icv_add_test_dir(saliency_tool test_saliency_tool e2e cgpip)
if(TARGET test_saliency_tool)
  add_dependencies(test_saliency_tool icv-saliency)
endif()

# icv-autolearn end to end on the simulated table scene (icv-sim).
icv_add_test_dir(autolearn test_autolearn e2e cgpip icv_autolearn)
if(TARGET test_autolearn)
  add_dependencies(test_autolearn icv-autolearn icv-sim)
endif()

# docs/architecture.md's library graph is the targets' graph (cmake --graphviz in a scratch folder).
add_test(NAME Architecture.DocumentedGraphIsTheBuildGraph
  COMMAND ${CMAKE_COMMAND} -DMODE=check -DSOURCE=${PROJECT_SOURCE_DIR}
          -DWORK=${CMAKE_BINARY_DIR}/architecture-check -P ${PROJECT_SOURCE_DIR}/cmake/architecture.cmake)
set_tests_properties(Architecture.DocumentedGraphIsTheBuildGraph PROPERTIES LABELS docs TIMEOUT 300)
