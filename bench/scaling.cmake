lpm_add_bench(bench_scaling SOURCES ${CMAKE_CURRENT_LIST_DIR}/scaling_bench.cpp LIBS lpm_time lpm_forms)
