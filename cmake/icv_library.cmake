# icv_library(TARGET EXPORT_NAME [sources...]): one library folder in the project's layout — its
# sources (src/*.cpp unless given), alias icvision::EXPORT_NAME, and its own include/ folder as the
# only one it exports (so using another library's headers means linking it). Links are the
# caller's: target_link_libraries after this call.
function(icv_library target export_name)
  set(sources ${ARGN})
  if(NOT sources)
    file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
  endif()
  add_library(${target} ${sources})
  add_library(icvision::${export_name} ALIAS ${target})
  set_target_properties(${target} PROPERTIES EXPORT_NAME ${export_name})
  target_include_directories(${target} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:include>)
endfunction()
