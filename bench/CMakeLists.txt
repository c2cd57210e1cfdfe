# Google Benchmark programs; each concern adds its own file here via lpm_add_bench.
function(lpm_add_bench name)
  cmake_parse_arguments(B "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${B_SOURCES})
  target_link_libraries(${name} PRIVATE benchmark::benchmark ${B_LIBS})
endfunction()

file(GLOB _lpm_bench_files CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cmake)
foreach(_f ${_lpm_bench_files})
  include(${_f})
endforeach()
