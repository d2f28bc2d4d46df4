# icv_geometry: the iCub's eye kinematics (head v1 and v2), camera models from icubEyes.ini, and the
# gaze controller's queries (projection, triangulation, ray-plane). Eigen and icv_base only.
file(GLOB ICV_GEOMETRY_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(icv_geometry ${ICV_GEOMETRY_SOURCES})
add_library(icvision::geometry ALIAS icv_geometry)
set_target_properties(icv_geometry PROPERTIES EXPORT_NAME geometry)
target_include_directories(icv_geometry PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>)
target_link_libraries(icv_geometry PUBLIC Eigen3::Eigen icv_base)
