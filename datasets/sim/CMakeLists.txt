# icv_sim: the stereo simulator behind icv-sim (docs/sim.md): a table scene ray-cast through the
# iCub's eye chains and calibrated cameras, with exact masks and 3D truth, written as dataDumper
# recordings. Not installed: it is the project's own data generator, like icv-make-demo.
file(GLOB ICV_SIM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(icv_sim STATIC ${ICV_SIM_SOURCES})
target_include_directories(icv_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(icv_sim PUBLIC icv_geometry icv_hardware icv_base Eigen3::Eigen nlohmann_json::nlohmann_json
  opencv_core opencv_imgcodecs TBB::tbb)
