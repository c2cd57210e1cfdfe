# End-to-end checks of the `lpm` command: exit codes, error messages, output layout.
add_test(NAME lpm_cli COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_cli.py $<TARGET_FILE:lpm>
         ${PROJECT_SOURCE_DIR})
set_tests_properties(lpm_cli PROPERTIES LABELS fast)
# Every shipped problem under ARKODE (SSP_RK2, SSP_RK3, RK4 at its CFL; DP5 and BS3 adaptive)
# with `--set time.integrator=arkode` alone, at tiny settings: each runs to the end (or lpm says
# why it cannot, which fails the test).
add_test(NAME every_problem_every_integrator
         COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/integrator_table.py --smoke
                 --lpm $<TARGET_FILE:lpm> --output-dir ${CMAKE_CURRENT_BINARY_DIR}/integrator_smoke)
set_tests_properties(every_problem_every_integrator PROPERTIES LABELS fast)
# Total mass and energy of every shipped shock and free-surface problem without outflow sides
# (summary.json "conservation"), at coarse spacings.
add_test(NAME conservation_totals COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_conservation.py
         $<TARGET_FILE:lpm> ${PROJECT_SOURCE_DIR})
set_tests_properties(conservation_totals PROPERTIES LABELS fast)
# Checkpoint and restart: restarted runs end bit for bit as uninterrupted ones (native, ARKODE at
# fixed and CFL steps; adaptive within tolerance), and bad checkpoints are refused with exit 2.
add_test(NAME lpm_restart COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_restart.py $<TARGET_FILE:lpm>
         ${PROJECT_SOURCE_DIR})
set_tests_properties(lpm_restart PROPERTIES LABELS fast)
# scheme.operator_reuse and scheme.stencil_reuse: reuse decided by the bound, the error on the
# pulse and the disk, the same bits on two threads, refused where they do not apply.
add_test(NAME operator_reuse COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_operator_reuse.py $<TARGET_FILE:lpm>
         ${PROJECT_SOURCE_DIR})
set_tests_properties(operator_reuse PROPERTIES LABELS fast)
# A full disk at several fill levels (a tmpfs in a private mount namespace; skipped where none can
# be mounted): exit 1 with one message, no crash, no temporary file, the earlier files whole.
add_test(NAME lpm_disk_full COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_disk_full.py $<TARGET_FILE:lpm>
         ${PROJECT_SOURCE_DIR})
set_tests_properties(lpm_disk_full PROPERTIES LABELS fast SKIP_RETURN_CODE 77)
# 2,500 seeded mutations of the shipped problem files through `lpm check`: every one exit 0 or 2
# (naming the file) within 10 s.
add_test(NAME lpm_mutations COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_mutations.py $<TARGET_FILE:lpm>
         ${PROJECT_SOURCE_DIR} 2500 1)
set_tests_properties(lpm_mutations PROPERTIES LABELS fast)
# libFuzzer over the problem-file and checkpoint readers, 60 s each from their seeds (problems/,
# fuzz/corpus/checkpoint; clang builds them in its own directory): no crash, hang or sanitizer report.
add_test(NAME fuzz_readers COMMAND ${PROJECT_SOURCE_DIR}/scripts/fuzz.sh 60 ${CMAKE_BINARY_DIR}/fuzz-build)
set_tests_properties(fuzz_readers PROPERTIES LABELS "fuzz;slow" SKIP_RETURN_CODE 77 TIMEOUT 3600)
# The fast suite under ASan + UBSan in its own build (scripts/sanitize.sh; .ci/run runs it too).
add_test(NAME sanitized_fast_suite COMMAND ${PROJECT_SOURCE_DIR}/scripts/sanitize.sh ${CMAKE_BINARY_DIR}/sanitize-build)
set_tests_properties(sanitized_fast_suite PROPERTIES LABELS "sanitize;slow" TIMEOUT 5400)
