lpm_add_test(test_multid HAS_SLOW SOURCES test_multid.cpp LIBS lpm_run)
target_compile_definitions(test_multid PRIVATE LPM_PROBLEMS_DIR="${PROJECT_SOURCE_DIR}/problems")
