add_library(lpm_geometry INTERFACE)
target_include_directories(lpm_geometry INTERFACE ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(lpm_geometry INTERFACE Eigen3::Eigen)
