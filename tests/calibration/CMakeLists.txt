# Tests of the installation-angle calibration (issue 5): the library, and `usbl calibrate`.
usbl_add_gtest(test_calibration SOURCES test_calibration.cpp test_calibrate_cli.cpp DEPENDS usbl::calibration)
target_compile_definitions(test_calibration PRIVATE USBL_EXECUTABLE="$<TARGET_FILE:usbl>")
add_dependencies(test_calibration usbl)
