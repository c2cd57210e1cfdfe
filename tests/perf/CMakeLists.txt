lpm_add_test(test_threads SOURCES test_threads.cpp test_operator_rows.cpp LIBS lpm_time lpm_forms lpm_arkode)
lpm_add_test(test_morton SOURCES test_morton.cpp LIBS lpm_particles)
