# icv_world: the world model (localised objects smoothed over frames) and its mirrors in the iCub's
# world models (MoBeE, objectsPropertiesCollector) as YARP command Bottles.
icv_library(icv_world world)
target_link_libraries(icv_world PUBLIC icv_hardware Eigen3::Eigen nlohmann_json::nlohmann_json)
