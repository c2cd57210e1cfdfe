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

# Real clients read the series (tests/output/test_readers.py): the samples above and an lpm run
# whose particles move. meshio in the fast suite; ParaView's pvpython under the label `paraview`,
# skipped with a message where it is absent (scripts/bootstrap.sh installs it with `paraview`).
set(_run_series ${CMAKE_CURRENT_BINARY_DIR}/run_series)
add_test(NAME output_run_series
  COMMAND $<TARGET_FILE:lpm> run ${PROJECT_SOURCE_DIR}/problems/sod_2d.toml --output ${_run_series} --overwrite
          --set particles.spacing=0.02 --set time.end_time=0.05 --set "output.times=[0.025, 0.05]"
          --set output.progress_seconds=0)
set_tests_properties(output_run_series PROPERTIES LABELS fast FIXTURES_SETUP output_run_series)
set(_series ${_samples}/1d ${_samples}/2d ${_samples}/3d ${_run_series})
execute_process(COMMAND ${LPM_SYSTEM_PYTHON} -c "import meshio, h5py"
  RESULT_VARIABLE _meshio_missing OUTPUT_QUIET ERROR_QUIET)
if(_meshio_missing EQUAL 0)
  add_test(NAME output_meshio_reads_series
    COMMAND ${LPM_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_readers.py meshio ${_series})
  set_tests_properties(output_meshio_reads_series PROPERTIES LABELS fast
                       FIXTURES_REQUIRED "output_samples;output_run_series")
else()
  message(STATUS "lpm: ${LPM_SYSTEM_PYTHON} lacks meshio (python3-meshio); skipping output_meshio_reads_series")
endif()
find_program(LPM_PVPYTHON pvpython)
if(LPM_PVPYTHON)
  add_test(NAME output_paraview_reads_series
    COMMAND ${LPM_PVPYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_readers.py paraview ${_series})
else()
  add_test(NAME output_paraview_reads_series
    COMMAND ${CMAKE_COMMAND} -E echo "pvpython not found (Debian: paraview, python3-paraview): skipped")
  set_tests_properties(output_paraview_reads_series PROPERTIES SKIP_REGULAR_EXPRESSION "skipped")
endif()
set_tests_properties(output_paraview_reads_series PROPERTIES LABELS paraview
                     FIXTURES_REQUIRED "output_samples;output_run_series")
