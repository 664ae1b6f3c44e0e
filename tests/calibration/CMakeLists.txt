# Tests of the installation-angle calibration: the library, and `usbl calibrate`.
# The sound-velocity tests make their truth with the simulator's independent eigenray solver
# (the test links simulation; the calibration library itself does not).
usbl_add_gtest(test_calibration SOURCES test_calibration.cpp test_calibrate_cli.cpp test_sound_velocity_calibration.cpp
               test_calibration_run.cpp test_fix_checks.cpp test_planner.cpp test_variance_components.cpp
               test_reference_track.cpp test_mounting.cpp
               DEPENDS usbl::calibration usbl::simulation)
target_compile_definitions(test_calibration PRIVATE USBL_EXECUTABLE="$<TARGET_FILE:usbl>")
add_dependencies(test_calibration usbl)
