add_library(lpm_run STATIC Restart.cpp Run.cpp RunDirectory.cpp Stop.cpp Versions.cpp)
add_dependencies(lpm_run lpm_git_revision)
target_include_directories(lpm_run PRIVATE ${LPM_GENERATED_DIR})
target_compile_definitions(lpm_run PRIVATE LPM_VERSION="${PROJECT_VERSION}")
if(KLU_FOUND)
  target_compile_definitions(lpm_run PRIVATE LPM_KLU_VERSION="${KLU_VERSION}")
endif()
target_link_libraries(lpm_run PUBLIC lpm_config lpm_setup lpm_problem_reference lpm_output lpm_time lpm_forms lpm_arkode
                      PRIVATE CLI11::CLI11 nanoflann::nanoflann SUNDIALS::arkode)

add_executable(lpm main.cpp)
target_compile_definitions(lpm PRIVATE LPM_PROBLEMS_DIR="${PROJECT_SOURCE_DIR}/problems")
target_link_libraries(lpm PRIVATE lpm_run CLI11::CLI11)
