lpm_add_test(test_wls
  SOURCES test_wls_exactness.cpp test_wls_convergence.cpp test_wls_stencils.cpp test_wls_degenerate.cpp test_wls_api.cpp test_wls_fit_paths.cpp
  LIBS lpm_wls)
