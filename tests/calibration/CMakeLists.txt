# Tests of the installation-angle calibration (issue 5).
usbl_add_gtest(test_calibration SOURCES test_calibration.cpp DEPENDS usbl::calibration)
