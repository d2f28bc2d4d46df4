# icv_saliency: the Itti-Koch-Niebur saliency model, winner-take-all with inhibition of return (in
# the image and, through icv_geometry, in the robot's frame), the baselines (spectral residual from
# OpenCV contrib, a centred Gaussian) and the CC metric. Knows nothing of the pipeline.
file(GLOB ICV_SALIENCY_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(icv_saliency ${ICV_SALIENCY_SOURCES})
add_library(icvision::saliency ALIAS icv_saliency)
set_target_properties(icv_saliency PROPERTIES EXPORT_NAME saliency)
target_include_directories(icv_saliency PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>)
target_link_libraries(icv_saliency PUBLIC icv_geometry icv_base opencv_core opencv_imgproc PRIVATE opencv_saliency TBB::tbb)
