# The study scripts against the real lpm binary. The convergence ladder on the linear sound wave
# is fast (a few seconds); its check runs on the CSV it writes. Figure 1 at 1200 particles is slow.
execute_process(COMMAND /usr/bin/python3 -c "import numpy, h5py, matplotlib, tomllib"
  RESULT_VARIABLE _scripts_python_missing OUTPUT_QUIET ERROR_QUIET)
if(NOT _scripts_python_missing EQUAL 0)
  message(STATUS "lpm: /usr/bin/python3 lacks numpy/h5py/matplotlib/tomllib; skipping the script tests")
  return()
endif()

add_test(NAME scripts_convergence
  COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/convergence.py
          ${PROJECT_SOURCE_DIR}/problems/sound_wave_1d.toml --methods upwind,beam_warming
          --particles 50,100,200 --output-dir ${CMAKE_CURRENT_BINARY_DIR}/conv --lpm $<TARGET_FILE:lpm>)
set_tests_properties(scripts_convergence PROPERTIES LABELS fast FIXTURES_SETUP scripts_conv_csv)

add_test(NAME scripts_convergence_check
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_convergence.py
          ${CMAKE_CURRENT_BINARY_DIR}/conv/convergence.csv ${PROJECT_SOURCE_DIR}/scripts)
set_tests_properties(scripts_convergence_check PROPERTIES LABELS fast FIXTURES_REQUIRED scripts_conv_csv)

add_test(NAME scripts_figure1
  COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/figure1.py --particles 1200
          --output-dir ${CMAKE_CURRENT_BINARY_DIR}/figure1 --lpm $<TARGET_FILE:lpm>)
set_tests_properties(scripts_figure1 PROPERTIES LABELS slow)
