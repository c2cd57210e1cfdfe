# libFuzzer targets (LPM_FUZZ=ON with clang; scripts/fuzz.sh builds and runs them).
add_executable(fuzz_problem fuzz_problem.cpp)
add_executable(fuzz_checkpoint fuzz_checkpoint.cpp)
add_executable(fuzz_checkpoint_hdf5 fuzz_checkpoint.cpp)
target_compile_definitions(fuzz_checkpoint_hdf5 PRIVATE LPM_FUZZ_SEALED)
foreach(target fuzz_problem fuzz_checkpoint fuzz_checkpoint_hdf5)
  target_link_libraries(${target} PRIVATE lpm_run lpm_output)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
endforeach()
