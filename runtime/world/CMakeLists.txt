# icv_world: the world model (localised objects smoothed over frames) and its mirrors in the iCub's
# world models (MoBeE, objectsPropertiesCollector) as YARP command Bottles.
file(GLOB ICV_WORLD_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(icv_world ${ICV_WORLD_SOURCES})
add_library(icvision::world ALIAS icv_world)
set_target_properties(icv_world PROPERTIES EXPORT_NAME world)
target_include_directories(icv_world PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>)
target_link_libraries(icv_world PUBLIC icv_hardware Eigen3::Eigen nlohmann_json::nlohmann_json)
