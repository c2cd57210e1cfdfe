lpm_add_test(test_arkode SOURCES test_arkode.cpp LIBS lpm_arkode)
