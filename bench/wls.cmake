lpm_add_bench(bench_wls SOURCES ${CMAKE_CURRENT_LIST_DIR}/wls_bench.cpp LIBS lpm_wls)
