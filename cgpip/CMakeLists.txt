file(GLOB CGPIP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(cgpip ${CGPIP_SOURCES})
add_library(icvision::cgpip ALIAS cgpip)
# Position-independent: filter plugins (shared libraries) link it.
set_target_properties(cgpip PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(cgpip PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${CMAKE_BINARY_DIR}/generated>)
target_link_libraries(cgpip PUBLIC ${OpenCV_LIBS} nlohmann_json::nlohmann_json PRIVATE TBB::tbb)
target_include_directories(cgpip SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
