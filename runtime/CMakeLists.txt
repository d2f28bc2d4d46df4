# icv_runtime: icImage (one method per function of the table) and the icFilter base class that
# emitted and hand-written filters derive from. Position-independent: plugins link it.
add_library(icv_runtime src/icimage.cpp src/icfilter.cpp)
add_library(icvision::runtime ALIAS icv_runtime)
set_target_properties(icv_runtime PROPERTIES EXPORT_NAME runtime POSITION_INDEPENDENT_CODE ON)
target_include_directories(icv_runtime PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>)
target_link_libraries(icv_runtime PUBLIC cgpip)

# icv_pipeline: what runs filters on streams: loading and compiling filters, blobs, the per-frame
# pipeline, its stages and sinks.
file(GLOB ICV_PIPELINE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/pipeline/*.cpp)
add_library(icv_pipeline src/filters.cpp src/filter_compiler.cpp src/plugin_toolchain.cpp src/blobs.cpp ${ICV_PIPELINE_SOURCES})
add_library(icvision::pipeline ALIAS icv_pipeline)
set_target_properties(icv_pipeline PROPERTIES EXPORT_NAME pipeline)
target_include_directories(icv_pipeline PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>)
target_link_libraries(icv_pipeline PUBLIC icv_runtime icv_hardware icv_geometry icv_localisation icv_world icv_saliency TBB::tbb PRIVATE ${CMAKE_DL_LIBS})

# How icv-run compiles an emitted .cpp into a plugin: the compiler, flags, headers and libraries,
# as share/icvision/plugin-toolchain.json beside bin/ (one for the build tree, one installed).
include(GNUInstallDirs)
set(ICV_PLUGIN_FLAGS -std=c++20 -O2 -fPIC -shared -Wl,--exclude-libs,ALL)
if(ICV_SANITIZE)
  list(APPEND ICV_PLUGIN_FLAGS -fsanitize=address,undefined)
endif()
set(ICV_PLUGIN_SYSTEM_LIBS)
foreach(lib opencv_imgcodecs opencv_imgproc opencv_ml opencv_core TBB::tbb)
  list(APPEND ICV_PLUGIN_SYSTEM_LIBS "$<TARGET_FILE:${lib}>")
endforeach()
function(icv_json_array out)
  set(items)
  foreach(item ${ARGN})
    list(APPEND items "\"${item}\"")
  endforeach()
  list(JOIN items ", " joined)
  set(${out} "[${joined}]" PARENT_SCOPE)
endfunction()
icv_json_array(flags_json ${ICV_PLUGIN_FLAGS})
icv_json_array(build_includes_json ${CMAKE_CURRENT_SOURCE_DIR}/include ${PROJECT_SOURCE_DIR}/cgpip/include
  ${CMAKE_BINARY_DIR}/generated ${OpenCV_INCLUDE_DIRS})
icv_json_array(build_link_json "$<TARGET_FILE:icv_runtime>" "$<TARGET_FILE:cgpip>" ${ICV_PLUGIN_SYSTEM_LIBS})
# The installed file names the prefix given at install time (cmake --install --prefix): @ICV_PREFIX@
# is replaced then (cmake/icvision-install.cmake).
icv_json_array(install_includes_json @ICV_PREFIX@/${CMAKE_INSTALL_INCLUDEDIR} ${OpenCV_INCLUDE_DIRS})
icv_json_array(install_link_json @ICV_PREFIX@/${CMAKE_INSTALL_LIBDIR}/libicv_runtime.a
  @ICV_PREFIX@/${CMAKE_INSTALL_LIBDIR}/libcgpip.a ${ICV_PLUGIN_SYSTEM_LIBS})
file(GENERATE OUTPUT ${CMAKE_BINARY_DIR}/share/icvision/plugin-toolchain.json CONTENT
  "{\"cxx\": \"${CMAKE_CXX_COMPILER}\", \"flags\": ${flags_json},\n \"include_dirs\": ${build_includes_json},\n \"link\": ${build_link_json}}\n")
file(GENERATE OUTPUT ${CMAKE_BINARY_DIR}/generated/plugin-toolchain-install.json CONTENT
  "{\"cxx\": \"${CMAKE_CXX_COMPILER}\", \"flags\": ${flags_json},\n \"include_dirs\": ${install_includes_json},\n \"link\": ${install_link_json}}\n")

# icv_geometry: the iCub's eye kinematics (head v1 and v2), camera models from icubEyes.ini, and the
# gaze controller's queries (projection, triangulation, ray-plane). Eigen only; cgpip for InputError.
file(GLOB ICV_GEOMETRY_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/geometry/*.cpp)
add_library(icv_geometry ${ICV_GEOMETRY_SOURCES})
add_library(icvision::geometry ALIAS icv_geometry)
set_target_properties(icv_geometry PROPERTIES EXPORT_NAME geometry)
target_include_directories(icv_geometry PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>)
target_link_libraries(icv_geometry PUBLIC Eigen3::Eigen cgpip)

# icv_localisation: localisers from blob centres and encoders to 3D (geometric + fitted transform, a
# small MLP in Eigen, and the hybrid of both), CSV tables, grouped cross-validation.
file(GLOB ICV_LOCALISATION_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/localisation/*.cpp)
add_library(icv_localisation ${ICV_LOCALISATION_SOURCES})
add_library(icvision::localisation ALIAS icv_localisation)
set_target_properties(icv_localisation PROPERTIES EXPORT_NAME localisation)
target_include_directories(icv_localisation PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>)
target_link_libraries(icv_localisation PUBLIC icv_geometry Eigen3::Eigen nlohmann_json::nlohmann_json cgpip)

# icv_stereo: dense disparity (SGBM with the iCub defaults scaled to the width, optional WLS),
# the Middlebury metrics and ground-truth readers, and the sparse-feature rough segmentation at a
# fixation point (FAST, Gabor descriptors, matching, clustering, training masks). OpenCV only (the
# top-level find_package(OpenCV) defines every module's target, contrib's ximgproc included).
file(GLOB ICV_STEREO_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/stereo/*.cpp)
add_library(icv_stereo ${ICV_STEREO_SOURCES})
add_library(icvision::stereo ALIAS icv_stereo)
set_target_properties(icv_stereo PROPERTIES EXPORT_NAME stereo)
target_include_directories(icv_stereo PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>)
target_link_libraries(icv_stereo PUBLIC cgpip opencv_calib3d opencv_features2d opencv_ximgproc)

# icv_world: the world model (localised objects smoothed over frames) and its mirrors in the iCub's
# world models (MoBeE, objectsPropertiesCollector) as YARP command Bottles.
file(GLOB ICV_WORLD_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/world/*.cpp)
add_library(icv_world ${ICV_WORLD_SOURCES})
add_library(icvision::world ALIAS icv_world)
set_target_properties(icv_world PROPERTIES EXPORT_NAME world)
target_include_directories(icv_world PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>)
target_link_libraries(icv_world PUBLIC icv_hardware Eigen3::Eigen nlohmann_json::nlohmann_json)

# icv_saliency: the Itti-Koch-Niebur saliency model, winner-take-all with inhibition of return (in
# the image and, through icv_geometry, in the robot's frame), the baselines (spectral residual from
# OpenCV contrib, a centred Gaussian) and the CC metric. Knows nothing of the pipeline.
file(GLOB ICV_SALIENCY_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/saliency/*.cpp)
add_library(icv_saliency ${ICV_SALIENCY_SOURCES})
add_library(icvision::saliency ALIAS icv_saliency)
set_target_properties(icv_saliency PROPERTIES EXPORT_NAME saliency)
target_include_directories(icv_saliency PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>)
target_link_libraries(icv_saliency PUBLIC icv_geometry cgpip ${OpenCV_LIBS} PRIVATE opencv_saliency TBB::tbb)

# icv_autolearn: the autonomous-learning loop (saliency -> fixation -> stereo segmentation ->
# CGP-IP), one detector per object, no human mask.
file(GLOB ICV_AUTOLEARN_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/autolearn/*.cpp)
add_library(icv_autolearn ${ICV_AUTOLEARN_SOURCES})
add_library(icvision::autolearn ALIAS icv_autolearn)
set_target_properties(icv_autolearn PROPERTIES EXPORT_NAME autolearn)
target_include_directories(icv_autolearn PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>)
target_link_libraries(icv_autolearn PUBLIC icv_saliency icv_stereo cgpip)
