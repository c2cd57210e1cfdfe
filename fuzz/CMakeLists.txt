# libFuzzer targets (LPM_FUZZ=ON with clang; scripts/fuzz.sh builds and runs them).
foreach(target fuzz_problem fuzz_checkpoint)
  add_executable(${target} ${target}.cpp)
  target_link_libraries(${target} PRIVATE lpm_run lpm_output)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
endforeach()
