# The time-scheme study scripts against the real lpm binary, on a tiny Gaussian pulse (100
# particles to t = 0.002, a 1600-cell grid reference): each study is a few lpm runs of well under
# a second. The same study runs with the shared reference and with each run's own, so that the
# check can compare the script's norms with lpm's.
execute_process(COMMAND /usr/bin/python3 -c "import numpy, h5py, matplotlib, tomllib"
  RESULT_VARIABLE _timeschemes_python_missing OUTPUT_QUIET ERROR_QUIET)
if(NOT _timeschemes_python_missing EQUAL 0)
  message(STATUS "lpm: /usr/bin/python3 lacks numpy/h5py/matplotlib/tomllib; skipping the time-scheme script tests")
  return()
endif()

set(_scripts ${PROJECT_SOURCE_DIR}/scripts)
set(_check ${CMAKE_CURRENT_SOURCE_DIR}/check_time_schemes.py)
set(_tiny ${PROJECT_SOURCE_DIR}/problems/gaussian_pulse_1d.toml --particles 100 --time 0.002
          --set reference.grid_cells=1600)

add_test(NAME timeschemes_units COMMAND /usr/bin/python3 ${_check} units ${_scripts})
set_tests_properties(timeschemes_units PROPERTIES LABELS fast)

foreach(_reference auto per-run)
  add_test(NAME timeschemes_study_${_reference}
    COMMAND /usr/bin/python3 ${_scripts}/compare_time_schemes.py ${_tiny}
            --configs ${CMAKE_CURRENT_SOURCE_DIR}/tiny_configs.txt --reference ${_reference}
            --output-dir ${CMAKE_CURRENT_BINARY_DIR}/study_${_reference} --lpm $<TARGET_FILE:lpm>)
  set_tests_properties(timeschemes_study_${_reference} PROPERTIES LABELS fast FIXTURES_SETUP timeschemes_study)
endforeach()

add_test(NAME timeschemes_study_check
  COMMAND /usr/bin/python3 ${_check} study ${_scripts} ${CMAKE_CURRENT_BINARY_DIR}/study_auto
          ${CMAKE_CURRENT_BINARY_DIR}/study_per-run)
set_tests_properties(timeschemes_study_check PROPERTIES LABELS fast FIXTURES_REQUIRED timeschemes_study)

add_test(NAME timeschemes_plot_dt
  COMMAND /usr/bin/python3 ${_check} plot_dt ${_scripts} ${CMAKE_CURRENT_BINARY_DIR}/study_auto)
set_tests_properties(timeschemes_plot_dt PROPERTIES LABELS fast FIXTURES_REQUIRED timeschemes_study)

add_test(NAME timeschemes_failed_config
  COMMAND /usr/bin/python3 ${_check} failing ${_scripts} $<TARGET_FILE:lpm>
          ${PROJECT_SOURCE_DIR}/problems/gaussian_pulse_1d.toml ${CMAKE_CURRENT_SOURCE_DIR}/failing_configs.txt
          ${CMAKE_CURRENT_BINARY_DIR}/failing -- --particles 100 --time 0.002 --set reference.grid_cells=1600)
set_tests_properties(timeschemes_failed_config PROPERTIES LABELS fast)
