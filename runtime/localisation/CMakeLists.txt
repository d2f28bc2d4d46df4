# icv_localisation: localisers from blob centres and encoders to 3D (geometric + fitted transform, a
# small MLP in Eigen, and the hybrid of both), CSV tables, grouped cross-validation.
file(GLOB ICV_LOCALISATION_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(icv_localisation ${ICV_LOCALISATION_SOURCES})
add_library(icvision::localisation ALIAS icv_localisation)
set_target_properties(icv_localisation PROPERTIES EXPORT_NAME localisation)
target_include_directories(icv_localisation PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>)
target_link_libraries(icv_localisation PUBLIC icv_geometry Eigen3::Eigen nlohmann_json::nlohmann_json icv_base)
