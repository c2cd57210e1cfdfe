lpm_add_test(test_mol_state SOURCES test_mol_state.cpp LIBS lpm_forms)
lpm_add_test(test_mol_pulse HAS_SLOW SOURCES test_mol_pulse.cpp LIBS lpm_forms lpm_reference)
lpm_add_test(test_mol_2d HAS_SLOW SOURCES test_mol_2d.cpp LIBS lpm_forms lpm_setup lpm_problem_reference)
target_compile_definitions(test_mol_2d PRIVATE LPM_PROBLEMS_DIR="${PROJECT_SOURCE_DIR}/problems")
