# test_codegen: pruning, emitting, and the equivalence of emitted filters with the interpreter. The
# tests compile emitted code with the system compiler, so they get its command line from here.
icv_add_test_dir(codegen test_codegen e2e icv_codegen icv_runtime cgpip)
if(TARGET test_codegen)
  set(_icv_emit_includes
    ${PROJECT_SOURCE_DIR}/runtime/icimage/include ${PROJECT_SOURCE_DIR}/cgpip/include ${PROJECT_SOURCE_DIR}/base/include
    ${CMAKE_BINARY_DIR}/generated)
  list(TRANSFORM _icv_emit_includes PREPEND "-I")
  set(_icv_emit_system ${OpenCV_INCLUDE_DIRS})
  list(TRANSFORM _icv_emit_system PREPEND "-isystem")
  set(_icv_emit_sanitize "")
  if(ICV_SANITIZE)
    set(_icv_emit_sanitize "-fsanitize=address,undefined")
  endif()
  string(JOIN " " _icv_emit_cflags ${_icv_emit_includes} ${_icv_emit_system} ${_icv_emit_sanitize})
  set(_icv_emit_libs "$<TARGET_FILE:icv_runtime>" "$<TARGET_FILE:cgpip>" "$<TARGET_FILE:icv_base>")
  foreach(lib ${OpenCV_LIBS})
    list(APPEND _icv_emit_libs "$<TARGET_FILE:${lib}>")
  endforeach()
  list(APPEND _icv_emit_libs "$<TARGET_FILE:TBB::tbb>" "-lpthread" ${_icv_emit_sanitize})
  string(JOIN " " _icv_emit_ldflags ${_icv_emit_libs})
  target_compile_definitions(test_codegen PRIVATE
    ICV_CXX="${CMAKE_CXX_COMPILER}"
    ICV_EMIT_CFLAGS="${_icv_emit_cflags}"
    ICV_EMIT_LDFLAGS="${_icv_emit_ldflags}"
    ICV_CMAKE="${CMAKE_COMMAND}"
    ICV_BUILD_DIR="${CMAKE_BINARY_DIR}")
  add_dependencies(test_codegen cgpip-emit cgpip-prune cgpip-apply cgpip-evolve)
endif()
