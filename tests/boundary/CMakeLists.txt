lpm_add_test(test_boundary SOURCES test_boundary.cpp LIBS lpm_boundary)
lpm_add_test(test_free_surface HAS_SLOW SOURCES test_free_surface.cpp test_free_surface_problems.cpp
             LIBS lpm_boundary lpm_scene lpm_setup lpm_time lpm_run)
# The slow problem tests read the problem files of the source tree.
target_compile_definitions(test_free_surface PRIVATE LPM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
