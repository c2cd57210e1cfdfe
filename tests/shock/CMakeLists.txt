lpm_add_test(test_shock_tubes HAS_SLOW SOURCES test_shock_tubes.cpp LIBS lpm_run)
target_compile_definitions(test_shock_tubes PRIVATE LPM_PROBLEMS_DIR="${PROJECT_SOURCE_DIR}/problems")
