lpm_add_test(test_eos SOURCES test_eos.cpp LIBS lpm_eos)
