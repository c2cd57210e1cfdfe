lpm_add_test(test_lp1d SOURCES test_lp1d.cpp LIBS lpm_time lpm_setup lpm_problem_reference)
