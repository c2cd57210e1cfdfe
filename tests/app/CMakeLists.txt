# End-to-end checks of the `lpm` command: exit codes, error messages, output layout.
add_test(NAME lpm_cli COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_cli.py $<TARGET_FILE:lpm>
         ${PROJECT_SOURCE_DIR})
set_tests_properties(lpm_cli PROPERTIES LABELS fast)
