add_library(lpm_config STATIC Reader.cpp ProblemConfig.cpp)
target_link_libraries(lpm_config PUBLIC lpm_eos lpm_geometry lpm_scene lpm_forms lpm_arkode tomlplusplus::tomlplusplus fmt::fmt)
