# Tests of the `usbl` program itself: exit codes, one-line errors, outputs.
usbl_add_gtest(test_apps SOURCES test_cli.cpp test_influence_cli.cpp test_process_cli.cpp test_geometry_cli.cpp test_simulate_cli.cpp test_process_jobs.cpp test_bad_inputs.cpp test_calibrate_faults.cpp test_cli_traps.cpp test_console.cpp DEPENDS usbl::frontend)
target_compile_definitions(test_apps PRIVATE USBL_EXECUTABLE="$<TARGET_FILE:usbl>")
add_dependencies(test_apps usbl)
# Exports read back by independent readers (pynmea2, json, pyproj from Debian's python3).
add_test(NAME survey_exports_python
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_survey_exports.py $<TARGET_FILE:usbl>
                 $<TARGET_FILE:survey_forms> ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/survey_exports)
