lpm_add_test(test_problem_kinds SOURCES test_problem_kinds.cpp LIBS lpm_setup lpm_problem_reference)
target_compile_definitions(test_problem_kinds PRIVATE LPM_PROBLEMS_DIR="${PROJECT_SOURCE_DIR}/problems")
# The Kelvin-Helmholtz mode grows at the linear-theory rate as the spacing falls (h = 1/64, 1/128
# to t = 1; scripts/kh_growth.py computes both the rate and the theory).
add_test(NAME kelvin_helmholtz_growth COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_kh_growth.py
         $<TARGET_FILE:lpm> ${PROJECT_SOURCE_DIR})
set_tests_properties(kelvin_helmholtz_growth PROPERTIES LABELS slow ENVIRONMENT "OMP_NUM_THREADS=1")
# The slowly rotating liquid disk: the explicit run keeps the exact rotation (L1 bounds from the
# measured levels), and IMEX with KLU at CFL 50 reaches the explicit error in 1/20 of the steps.
add_test(NAME rotating_disk COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_rotating_disk.py
         $<TARGET_FILE:lpm> ${PROJECT_SOURCE_DIR})
set_tests_properties(rotating_disk PROPERTIES LABELS fast ENVIRONMENT "OMP_NUM_THREADS=1")
