lpm_add_test(test_boundary SOURCES test_boundary.cpp LIBS lpm_boundary)
lpm_add_test(test_free_surface SOURCES test_free_surface.cpp LIBS lpm_boundary lpm_scene lpm_time)
