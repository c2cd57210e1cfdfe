lpm_add_test(test_neighbors SOURCES test_neighbors.cpp LIBS lpm_neighbors)
