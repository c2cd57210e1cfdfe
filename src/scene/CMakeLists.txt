add_library(lpm_scene STATIC Lattice.cpp)
target_link_libraries(lpm_scene PUBLIC lpm_geometry lpm_particles lpm_eos PRIVATE fmt::fmt)

# Problem setup from the typed problem description.
add_library(lpm_setup STATIC Setup.cpp)
target_link_libraries(lpm_setup PUBLIC lpm_scene lpm_config)
