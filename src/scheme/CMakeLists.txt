add_library(lpm_scheme STATIC Sweep.cpp Conservative1D.cpp)
target_link_libraries(lpm_scheme PUBLIC lpm_wls lpm_eos lpm_particles)
