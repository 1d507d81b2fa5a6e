# Instruction-count benchmark image for QEMU (-icount shift=0), built in the cortex-m4f-tests
# tree; run by tools/target/bench_m4.sh. Add a module's library here when bench_list.inc uses it.
set(ROV_BENCH_LIBS rov_math)
foreach(m node app control nav proto param)
  if(TARGET rov_${m})
    list(APPEND ROV_BENCH_LIBS rov_${m})
  endif()
endforeach()
rov_target_image(bench_m4 SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/bench_m4.c
                 ${CMAKE_CURRENT_SOURCE_DIR}/bench_fixtures.c LIBS ${ROV_BENCH_LIBS})
target_include_directories(bench_m4 PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
rov_warnings(bench_m4)
