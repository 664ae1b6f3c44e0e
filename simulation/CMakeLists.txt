# Scenario simulator (issue 4): scenario files, vessel trajectories, acoustic rendering, truth.
usbl_add_library(simulation
  SOURCES src/scenario.cpp src/trajectory.cpp src/simulator.cpp src/outputs.cpp src/validation.cpp src/eigenray.cpp
  DEPENDS usbl::dsp usbl::positioning Eigen3::Eigen
  PRIVATE_DEPENDS yaml-cpp)
