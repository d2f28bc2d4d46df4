# icv_saliency: the Itti-Koch-Niebur saliency model, winner-take-all with inhibition of return (in
# the image and, through icv_geometry, in the robot's frame), the baselines (spectral residual from
# OpenCV contrib, a centred Gaussian) and the CC metric. Knows nothing of the pipeline.
icv_library(icv_saliency saliency)
target_link_libraries(icv_saliency PUBLIC icv_geometry icv_base opencv_core opencv_imgproc PRIVATE opencv_saliency TBB::tbb)
