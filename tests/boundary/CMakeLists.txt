lpm_add_test(test_boundary SOURCES test_boundary.cpp LIBS lpm_boundary)
