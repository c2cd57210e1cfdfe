lpm_add_bench(bench_mol SOURCES ${CMAKE_CURRENT_LIST_DIR}/mol_bench.cpp LIBS lpm_forms)
