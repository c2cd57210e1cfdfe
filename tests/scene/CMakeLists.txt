lpm_add_test(test_scene SOURCES test_shapes.cpp test_lattice.cpp LIBS lpm_scene)
