# icv_demo: the demo data set's scene (a green tea box on a table), renderer and sampling behind
# icv-make-demo (tools/icv_make_demo.cpp), so the demo needs no external data. Not installed: it
# is the project's own data generator, like icv_sim.
file(GLOB ICV_DEMO_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(icv_demo STATIC ${ICV_DEMO_SOURCES})
target_include_directories(icv_demo PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(icv_demo PUBLIC icv_base opencv_core opencv_imgproc)
