# Each test program registers its fast cases (label "fast", the default set). Programs given
# HAS_SLOW also register the Catch2 cases tagged [slow] under the CTest label "slow"
# (`ctest -L slow`); programs without such cases register no empty slow entry.
include(CTest)
add_library(lpm_catch_main OBJECT catch_main.cpp)
target_link_libraries(lpm_catch_main PUBLIC Catch2::Catch2)

function(lpm_add_test name)
  cmake_parse_arguments(T "HAS_SLOW" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES} $<TARGET_OBJECTS:lpm_catch_main>)
  target_link_libraries(${name} PRIVATE Catch2::Catch2 ${T_LIBS})
  add_test(NAME ${name} COMMAND ${name} "~[slow]")
  # ctest runs tests side by side (-j): one thread each, and threads that sleep instead of spinning,
  # so that tests do not starve each other (test_threads sets its own thread counts).
  set(_env "OMP_NUM_THREADS=1;OMP_WAIT_POLICY=PASSIVE")
  set_tests_properties(${name} PROPERTIES LABELS fast ENVIRONMENT "${_env}")
  if(T_HAS_SLOW)
    add_test(NAME ${name}_slow COMMAND ${name} "[slow]")
    set_tests_properties(${name}_slow PROPERTIES LABELS slow ENVIRONMENT "${_env}")
  endif()
endfunction()

file(GLOB _lpm_test_dirs LIST_DIRECTORIES true CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(_d ${_lpm_test_dirs})
  if(IS_DIRECTORY ${_d} AND EXISTS ${_d}/CMakeLists.txt)
    add_subdirectory(${_d})
  endif()
endforeach()
