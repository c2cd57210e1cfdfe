add_library(lpm_eos INTERFACE)
target_include_directories(lpm_eos INTERFACE ${PROJECT_SOURCE_DIR}/src)
