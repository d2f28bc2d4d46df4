# icv_stereo: dense disparity (SGBM with the iCub defaults scaled to the width, optional WLS),
# the Middlebury metrics and ground-truth readers, and the sparse-feature rough segmentation at a
# fixation point (FAST, Gabor descriptors, matching, clustering, training masks). OpenCV and icv_base only (the
# top-level find_package(OpenCV) defines every module's target, contrib's ximgproc included).
file(GLOB ICV_STEREO_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(icv_stereo ${ICV_STEREO_SOURCES})
add_library(icvision::stereo ALIAS icv_stereo)
set_target_properties(icv_stereo PROPERTIES EXPORT_NAME stereo)
target_include_directories(icv_stereo PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>)
target_link_libraries(icv_stereo PUBLIC icv_base opencv_calib3d opencv_features2d opencv_ximgproc)
