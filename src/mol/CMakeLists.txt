# The method-of-lines semi-discretisation y' = f(t, y), for any explicit integrator.
add_library(lpm_mol STATIC SemiDiscretisation.cpp)
target_link_libraries(lpm_mol PUBLIC lpm_scheme lpm_neighbors lpm_boundary lpm_wls)
