# icv_autolearn: the autonomous-learning loop (saliency -> fixation -> stereo segmentation ->
# CGP-IP), one detector per object, no human mask.
icv_library(icv_autolearn autolearn)
target_link_libraries(icv_autolearn PUBLIC icv_saliency icv_stereo cgpip icv_base PRIVATE icv_codegen)
