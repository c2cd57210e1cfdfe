add_library(lpm_wls STATIC Options.cpp Fit.cpp Operators.cpp)
target_link_libraries(lpm_wls PUBLIC lpm_geometry Eigen3::Eigen)
# No fused multiply-adds in the fits: the batched fit's SIMD clones (Fit.cpp) then give the
# baseline's bits on every machine.
set_source_files_properties(Fit.cpp PROPERTIES COMPILE_OPTIONS "-ffp-contract=off")
