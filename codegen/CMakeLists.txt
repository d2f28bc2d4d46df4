# icv_codegen: pruning genomes and emitting them as C++ (icv_runtime filters) or Graphviz.
icv_library(icv_codegen codegen src/prune.cpp src/emit.cpp)
target_link_libraries(icv_codegen PUBLIC cgpip icv_runtime nlohmann_json::nlohmann_json)
