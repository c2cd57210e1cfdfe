add_library(lpm_boundary STATIC Images.cpp FreeSurface.cpp)
target_link_libraries(lpm_boundary PUBLIC lpm_geometry lpm_particles lpm_eos lpm_neighbors lpm_wls)
