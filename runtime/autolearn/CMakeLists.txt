# icv_autolearn: the autonomous-learning loop (saliency -> fixation -> stereo segmentation ->
# CGP-IP), one detector per object, no human mask.
file(GLOB ICV_AUTOLEARN_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(icv_autolearn ${ICV_AUTOLEARN_SOURCES})
add_library(icvision::autolearn ALIAS icv_autolearn)
set_target_properties(icv_autolearn PROPERTIES EXPORT_NAME autolearn)
target_include_directories(icv_autolearn PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>)
target_link_libraries(icv_autolearn PUBLIC icv_saliency icv_stereo cgpip icv_base PRIVATE icv_codegen)
