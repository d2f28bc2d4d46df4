# Header-only: the flag helpers every tool shares (cli.hpp, flag_names.hpp, ...).
add_library(icv_tool_common INTERFACE)
target_include_directories(icv_tool_common INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(icv_tool_common INTERFACE cgpip CLI11::CLI11 icv_fast_malloc)

function(icv_add_tool name source)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE icv_tool_common ${ARGN})
endfunction()

icv_add_tool(cgpip-evolve cgpip_evolve.cpp TBB::tbb icv_mpi)
icv_add_tool(cgpip-apply cgpip_apply.cpp)
icv_add_tool(cgpip-score cgpip_score.cpp)
icv_add_tool(cgpip-prune cgpip_prune.cpp icv_codegen)
icv_add_tool(cgpip-emit cgpip_emit.cpp icv_codegen)
icv_add_tool(icv-run icv_run.cpp icv_pipeline)
icv_add_tool(icv-learn-loc icv_learn_loc.cpp icv_localisation)
icv_add_tool(icv-saliency icv_saliency.cpp icv_saliency)
icv_add_tool(icv-sim icv_sim.cpp icv_sim)
# icv-make-demo: renders the demo data set; run: build/bin/icv-make-demo --out build/demo-data [--seed N]
icv_add_tool(icv-make-demo icv_make_demo.cpp icv_demo)
icv_add_tool(icv-stereo icv_stereo.cpp icv_stereo)
icv_add_tool(icv-autolearn icv_autolearn.cpp icv_autolearn icv_pipeline icv_codegen icv_hardware icv_geometry TBB::tbb)

# cgpip-bench: its logic (scoring, suites, gates, reports) is a library the tests link too.
add_library(icv_bench STATIC bench/score.cpp bench/suite.cpp bench/suite_file.cpp bench/gates.cpp bench/reports.cpp bench/html_report.cpp
  bench/svg.cpp)
target_include_directories(icv_bench PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(icv_bench PUBLIC icv_pipeline icv_codegen cgpip TBB::tbb)
icv_add_tool(cgpip-bench cgpip_bench.cpp icv_bench icv_mpi)
