add_library(lpm_scheme STATIC Sweep.cpp Conservative1D.cpp PairwiseFlux.cpp)
target_link_libraries(lpm_scheme PUBLIC lpm_boundary lpm_wls lpm_eos lpm_particles)
