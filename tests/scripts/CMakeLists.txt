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

# work_precision.py end to end on tiny ladders (a few seconds each): the Gaussian pulse at N = 100,
# 200 to t = 0.002 with two configurations and one lpm rejects (skipped), and the liquid disk at
# N = 20, 40 to t = 0.001 against a 100-particle 1D radial run. One thread each, sleeping waits,
# so that the ARKODE runs do not spin against the other tests under ctest -j.
set(_wp_check ${CMAKE_CURRENT_SOURCE_DIR}/check_work_precision.py)
set(_wp_configs ${CMAKE_CURRENT_SOURCE_DIR}/wp_configs.txt)
add_test(NAME scripts_work_precision_units COMMAND /usr/bin/python3 ${_wp_check} units ${PROJECT_SOURCE_DIR}/scripts)
add_test(NAME scripts_work_precision
  COMMAND /usr/bin/python3 ${_wp_check} study ${PROJECT_SOURCE_DIR}/scripts $<TARGET_FILE:lpm>
          ${PROJECT_SOURCE_DIR}/problems/gaussian_pulse_1d.toml ${_wp_configs} ${CMAKE_CURRENT_BINARY_DIR}/wp_pulse
          -- --particles 100,200 --time 0.002 --set reference.grid_cells=1600)
add_test(NAME scripts_work_precision_radial
  COMMAND /usr/bin/python3 ${_wp_check} radial ${PROJECT_SOURCE_DIR}/scripts $<TARGET_FILE:lpm>
          ${PROJECT_SOURCE_DIR}/problems/liquid_disk_2d.toml ${PROJECT_SOURCE_DIR}/problems/liquid_disk_radial_1d.toml
          ${CMAKE_CURRENT_BINARY_DIR}/wp_disk -- --particles 20,40 --time 0.001 --radial-particles 100
          --configs ${_wp_configs})
set_tests_properties(scripts_work_precision_units scripts_work_precision scripts_work_precision_radial PROPERTIES
  LABELS fast ENVIRONMENT "OMP_NUM_THREADS=1;OMP_WAIT_POLICY=PASSIVE")

# grid_comparison.py end to end on one tube at one spacing (well under a second).
add_test(NAME scripts_grid_comparison
  COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/grid_comparison.py --lpm $<TARGET_FILE:lpm>
          --problems sod_1d --spacings 0.0025)
set_tests_properties(scripts_grid_comparison PROPERTIES LABELS fast)
