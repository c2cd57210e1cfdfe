lpm_add_test(test_arkode SOURCES test_arkode.cpp LIBS lpm_arkode)
lpm_add_test(test_mol_arkode SOURCES test_mol_arkode.cpp LIBS lpm_run)
target_compile_definitions(test_mol_arkode PRIVATE LPM_PROBLEMS_DIR="${PROJECT_SOURCE_DIR}/problems")
