lpm_add_test(test_lp1d HAS_SLOW SOURCES test_lp1d.cpp LIBS lpm_run)
lpm_add_test(test_beam_warming_grid SOURCES test_beam_warming_grid.cpp LIBS lpm_scheme lpm_neighbors)
lpm_add_test(test_radial HAS_SLOW SOURCES test_radial.cpp LIBS lpm_run lpm_time lpm_setup lpm_problem_reference)
lpm_add_test(test_pair_search SOURCES test_pair_search.cpp LIBS lpm_scheme lpm_boundary lpm_neighbors)
