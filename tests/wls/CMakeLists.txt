lpm_add_test(test_wls
  SOURCES test_wls_exactness.cpp test_wls_convergence.cpp
  LIBS lpm_wls)
