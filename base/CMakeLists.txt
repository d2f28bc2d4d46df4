# icv_base: what every library shares and none of them owns: the InputError that tools turn into
# exit 2, checked JSON reading, atomic file writes, time stamps and the portable random generator.
# OpenCV core and imgcodecs (for atomic image writes) and nlohmann-json only.
icv_library(icv_base base)
# Position-independent: filter plugins (shared libraries) link it through cgpip.
set_target_properties(icv_base PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(icv_base SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
target_link_libraries(icv_base PUBLIC opencv_core opencv_imgcodecs nlohmann_json::nlohmann_json)
