lpm_add_bench(bench_neighbors SOURCES ${CMAKE_CURRENT_LIST_DIR}/neighbors_bench.cpp LIBS lpm_neighbors)
