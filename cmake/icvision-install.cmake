# Installation: headers, the libraries, the tools, a CMake package (find_package(icvision) ->
# icvision::base, ::cgpip, ::runtime, ::codegen, ::hardware, ::pipeline), icvision.pc, and the plugin toolchain
# file with which the installed icv-run compiles .cpp filters.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

target_include_directories(cgpip PUBLIC $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)

install(TARGETS icv_base cgpip icv_runtime icv_codegen icv_hardware icv_pipeline icv_geometry icv_localisation icv_world icv_saliency icv_stereo EXPORT icvisionTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS cgpip-evolve cgpip-apply cgpip-score cgpip-prune cgpip-emit icv-run cgpip-bench icv-learn-loc icv-stereo icv-saliency icv-autolearn
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

install(DIRECTORY ${PROJECT_SOURCE_DIR}/cgpip/include/cgpip DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
  FILES_MATCHING PATTERN "*.hpp" PATTERN "*.def")
install(FILES ${CMAKE_BINARY_DIR}/generated/cgpip/version.hpp DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/cgpip)
set(ICV_INSTALLED_INCLUDE_DIRS base codegen hardware)
foreach(lib icimage pipeline geometry localisation world saliency stereo)
  list(APPEND ICV_INSTALLED_INCLUDE_DIRS runtime/${lib})
endforeach()
list(TRANSFORM ICV_INSTALLED_INCLUDE_DIRS PREPEND ${PROJECT_SOURCE_DIR}/)
list(TRANSFORM ICV_INSTALLED_INCLUDE_DIRS APPEND /include/icv)
install(DIRECTORY ${ICV_INSTALLED_INCLUDE_DIRS}
  DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} FILES_MATCHING PATTERN "*.hpp")

# How the installed icv-run compiles .cpp filters: the installed headers and libraries.
install(CODE "
  file(READ \"${CMAKE_BINARY_DIR}/generated/plugin-toolchain-install.json\" toolchain)
  string(REPLACE \"@ICV_PREFIX@\" \"\${CMAKE_INSTALL_PREFIX}\" toolchain \"\${toolchain}\")
  file(WRITE \"\$ENV{DESTDIR}\${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_DATADIR}/icvision/plugin-toolchain.json\" \"\${toolchain}\")
  message(STATUS \"Installing: \$ENV{DESTDIR}\${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_DATADIR}/icvision/plugin-toolchain.json\")")

set(ICV_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/icvision)
install(EXPORT icvisionTargets NAMESPACE icvision:: DESTINATION ${ICV_CMAKE_DIR})
configure_package_config_file(${CMAKE_CURRENT_LIST_DIR}/icvisionConfig.cmake.in
  ${CMAKE_BINARY_DIR}/generated/icvisionConfig.cmake INSTALL_DESTINATION ${ICV_CMAKE_DIR})
write_basic_package_version_file(${CMAKE_BINARY_DIR}/generated/icvisionConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_BINARY_DIR}/generated/icvisionConfig.cmake
  ${CMAKE_BINARY_DIR}/generated/icvisionConfigVersion.cmake DESTINATION ${ICV_CMAKE_DIR})

list(GET OpenCV_INCLUDE_DIRS 0 ICV_OPENCV_INCLUDE)
configure_file(${CMAKE_CURRENT_LIST_DIR}/icvision.pc.in ${CMAKE_BINARY_DIR}/generated/icvision.pc @ONLY)
install(FILES ${CMAKE_BINARY_DIR}/generated/icvision.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
