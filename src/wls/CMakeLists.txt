add_library(lpm_wls STATIC Options.cpp Fit.cpp Operators.cpp)
target_link_libraries(lpm_wls PUBLIC lpm_geometry Eigen3::Eigen)
