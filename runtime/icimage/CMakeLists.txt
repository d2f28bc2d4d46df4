# icv_runtime: icImage (one method per function of the table) and the icFilter base class that
# emitted and hand-written filters derive from. Position-independent: plugins link it.
add_library(icv_runtime src/icimage.cpp src/icfilter.cpp)
# The target keeps its name (icvision::runtime, libicv_runtime.a) for installed users and plugins.
add_library(icvision::runtime ALIAS icv_runtime)
set_target_properties(icv_runtime PROPERTIES EXPORT_NAME runtime POSITION_INDEPENDENT_CODE ON)
target_include_directories(icv_runtime PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>)
target_link_libraries(icv_runtime PUBLIC cgpip)
