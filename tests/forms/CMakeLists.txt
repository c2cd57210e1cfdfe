lpm_add_test(test_pairwise_form HAS_SLOW SOURCES test_pairwise_form.cpp LIBS lpm_run)
target_compile_definitions(test_pairwise_form PRIVATE LPM_PROBLEMS_DIR="${PROJECT_SOURCE_DIR}/problems")
lpm_add_test(test_conservative_form_1d HAS_SLOW SOURCES test_conservative_form_1d.cpp LIBS lpm_run)
target_compile_definitions(test_conservative_form_1d PRIVATE LPM_PROBLEMS_DIR="${PROJECT_SOURCE_DIR}/problems")
