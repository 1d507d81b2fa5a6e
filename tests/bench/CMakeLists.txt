# Benchmarks (make bench): one executable per tests/bench/<group>/bench_*.c, built in the
# optimised native-release tree. Each prints "key value" lines on stdout; tools/bench.sh
# gathers them into build/bench/results.json. Never run as unit tests.
function(rov_add_benches group)
  file(GLOB benches CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${group}/bench_*.c)
  foreach(b ${benches})
    get_filename_component(n ${b} NAME_WE)
    add_executable(${n} ${b})
    target_include_directories(${n} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/common)
    target_link_libraries(${n} PRIVATE ${ARGN} m)
    rov_warnings(${n})
  endforeach()
endfunction()

set(_groups control:rov_control nav:rov_nav app:rov_app plant:rovplant_static sil:rov_sil_lib)
foreach(g ${_groups})
  string(REPLACE ":" ";" gl ${g})
  list(GET gl 0 group)
  list(GET gl 1 lib)
  if(TARGET ${lib})
    rov_add_benches(${group} ${lib})
  endif()
endforeach()
