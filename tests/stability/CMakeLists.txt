# Stability at the extremes (issue 7): CFL limits by bisection, detection of instability by the
# `lpm` command, stiff liquids, strong shocks, long runs, perturbed lattices.
lpm_add_test(test_stability HAS_SLOW
  SOURCES test_cfl_limits.cpp test_detection.cpp test_extremes.cpp test_long_runs.cpp test_perturbed.cpp
  LIBS lpm_run)
target_compile_definitions(test_stability PRIVATE LPM_PROBLEMS_DIR="${PROJECT_SOURCE_DIR}/problems"
                                                   LPM_BINARY="$<TARGET_FILE:lpm>")
add_dependencies(test_stability lpm)
