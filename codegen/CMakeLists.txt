# icv_codegen: pruning genomes and emitting them as C++ (icv_runtime filters) or Graphviz.
add_library(icv_codegen src/prune.cpp src/emit.cpp)
add_library(icvision::codegen ALIAS icv_codegen)
set_target_properties(icv_codegen PROPERTIES EXPORT_NAME codegen)
target_include_directories(icv_codegen PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>)
target_link_libraries(icv_codegen PUBLIC cgpip icv_runtime nlohmann_json::nlohmann_json)
