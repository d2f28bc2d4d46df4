# icv_runtime: icImage (one method per function of the table) and the icFilter base class that
# emitted and hand-written filters derive from. Position-independent: plugins link it.
# The target keeps its name (icvision::runtime, libicv_runtime.a) for installed users and plugins.
icv_library(icv_runtime runtime)
set_target_properties(icv_runtime PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_link_libraries(icv_runtime PUBLIC cgpip)
