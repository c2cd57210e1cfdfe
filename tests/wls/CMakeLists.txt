lpm_add_test(test_wls
  SOURCES test_wls_exactness.cpp test_wls_convergence.cpp test_wls_stencils.cpp test_wls_degenerate.cpp test_wls_api.cpp test_wls_fit_paths.cpp test_wls_refit.cpp
  LIBS lpm_wls)
