# icv_pipeline: what runs filters on streams: loading and compiling filters, blobs, the per-frame
# pipeline, its stages and sinks.
icv_library(icv_pipeline pipeline)
target_link_libraries(icv_pipeline PUBLIC icv_runtime icv_hardware icv_geometry icv_localisation icv_world icv_saliency TBB::tbb
  PRIVATE ${CMAKE_DL_LIBS})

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
icv_json_array(build_includes_json ${PROJECT_SOURCE_DIR}/runtime/icimage/include ${PROJECT_SOURCE_DIR}/cgpip/include
  ${PROJECT_SOURCE_DIR}/base/include ${CMAKE_BINARY_DIR}/generated ${OpenCV_INCLUDE_DIRS})
icv_json_array(build_link_json "$<TARGET_FILE:icv_runtime>" "$<TARGET_FILE:cgpip>" "$<TARGET_FILE:icv_base>"
  ${ICV_PLUGIN_SYSTEM_LIBS})
# The installed file names the prefix given at install time (cmake --install --prefix): @ICV_PREFIX@
# is replaced then (cmake/icvision-install.cmake).
icv_json_array(install_includes_json @ICV_PREFIX@/${CMAKE_INSTALL_INCLUDEDIR} ${OpenCV_INCLUDE_DIRS})
icv_json_array(install_link_json @ICV_PREFIX@/${CMAKE_INSTALL_LIBDIR}/libicv_runtime.a
  @ICV_PREFIX@/${CMAKE_INSTALL_LIBDIR}/libcgpip.a @ICV_PREFIX@/${CMAKE_INSTALL_LIBDIR}/libicv_base.a
  ${ICV_PLUGIN_SYSTEM_LIBS})
file(GENERATE OUTPUT ${CMAKE_BINARY_DIR}/share/icvision/plugin-toolchain.json CONTENT
  "{\"cxx\": \"${CMAKE_CXX_COMPILER}\", \"flags\": ${flags_json},\n \"include_dirs\": ${build_includes_json},\n \"link\": ${build_link_json}}\n")
file(GENERATE OUTPUT ${CMAKE_BINARY_DIR}/generated/plugin-toolchain-install.json CONTENT
  "{\"cxx\": \"${CMAKE_CXX_COMPILER}\", \"flags\": ${flags_json},\n \"include_dirs\": ${install_includes_json},\n \"link\": ${install_link_json}}\n")
