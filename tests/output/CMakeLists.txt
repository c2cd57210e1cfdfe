lpm_add_test(test_output SOURCES test_snapshot.cpp test_xdmf.cpp test_json.cpp LIBS lpm_output)

# A small series in 1D, 2D and 3D for the checks below (and for trying the plot script by hand).
add_executable(write_sample_snapshots write_sample_snapshots.cpp)
target_link_libraries(write_sample_snapshots PRIVATE lpm_output)
set(_samples ${CMAKE_CURRENT_BINARY_DIR}/sample_snapshots)
add_test(NAME output_sample_snapshots COMMAND write_sample_snapshots ${_samples})
set_tests_properties(output_sample_snapshots PROPERTIES LABELS fast FIXTURES_SETUP output_samples)

find_program(LPM_XMLLINT xmllint)
if(LPM_XMLLINT)
  add_test(NAME output_xdmf_well_formed
    COMMAND ${LPM_XMLLINT} --noout ${_samples}/1d/snapshots.xmf ${_samples}/2d/snapshots.xmf
            ${_samples}/3d/snapshots.xmf)
  set_tests_properties(output_xdmf_well_formed PROPERTIES LABELS fast FIXTURES_REQUIRED output_samples)
endif()

# The Python scripts run under the system interpreter, which has numpy, h5py and matplotlib.
set(LPM_SYSTEM_PYTHON /usr/bin/python3)
execute_process(COMMAND ${LPM_SYSTEM_PYTHON} -c "import numpy, h5py, matplotlib"
  RESULT_VARIABLE _python_missing OUTPUT_QUIET ERROR_QUIET)
if(_python_missing EQUAL 0)
  add_test(NAME output_python_scripts
    COMMAND ${LPM_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_scripts.py
            ${PROJECT_SOURCE_DIR}/scripts ${_samples})
  set_tests_properties(output_python_scripts PROPERTIES LABELS fast FIXTURES_REQUIRED output_samples)
else()
  message(STATUS "lpm: ${LPM_SYSTEM_PYTHON} lacks numpy/h5py/matplotlib; skipping output_python_scripts")
endif()
