# Scenario simulator: scenario files, vessel trajectories, acoustic rendering, truth, and the
# validation chain (simulate, process, calibrate, compare with the truth).
usbl_add_library(simulation
  SOURCES src/scenario.cpp src/trajectory.cpp src/reference_trajectory.cpp src/simulator.cpp src/outputs.cpp src/validation.cpp src/validation_run.cpp src/validation_report.cpp src/calibration_survey.cpp
          src/calibration_job.cpp
  DEPENDS usbl::dsp usbl::positioning usbl::ocean usbl::io usbl::frontend usbl::calibration Eigen3::Eigen
  PRIVATE_DEPENDS yaml-cpp)
