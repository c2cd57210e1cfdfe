add_library(lpm_time STATIC NativeStepper.cpp)
target_link_libraries(lpm_time PUBLIC lpm_scheme lpm_neighbors lpm_boundary)
