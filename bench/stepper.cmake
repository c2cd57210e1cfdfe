lpm_add_bench(bench_stepper SOURCES ${CMAKE_CURRENT_LIST_DIR}/stepper_bench.cpp LIBS lpm_time)
