file(GLOB CGPIP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(cgpip ${CGPIP_SOURCES})
add_library(icvision::cgpip ALIAS cgpip)
# Position-independent: filter plugins (shared libraries) link it.
set_target_properties(cgpip PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(cgpip PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${CMAKE_BINARY_DIR}/generated>)
# Only the OpenCV modules cgpip uses: linking videoio (and its ~100 libraries) cost every tool
# 0.13 s of CPU at start-up in the dynamic linker. Targets that use videoio link it themselves.
target_link_libraries(cgpip PUBLIC icv_base opencv_core opencv_imgproc opencv_imgcodecs opencv_ml nlohmann_json::nlohmann_json
                      PRIVATE TBB::tbb)
target_include_directories(cgpip SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
