# icv_stereo: dense disparity (SGBM with the iCub defaults scaled to the width, optional WLS),
# the Middlebury metrics and ground-truth readers, and the sparse-feature rough segmentation at a
# fixation point (FAST, Gabor descriptors, matching, clustering, training masks). OpenCV and icv_base only (the
# top-level find_package(OpenCV) defines every module's target, contrib's ximgproc included).
icv_library(icv_stereo stereo)
target_link_libraries(icv_stereo PUBLIC icv_base opencv_calib3d opencv_features2d opencv_ximgproc)
