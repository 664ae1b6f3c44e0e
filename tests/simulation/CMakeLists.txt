usbl_add_gtest(test_simulation
  SOURCES test_scenario.cpp test_trajectory.cpp test_simulator.cpp test_sample.cpp test_validation.cpp test_layered.cpp test_validation_run.cpp test_reference_trajectory.cpp
  DEPENDS usbl::simulation)
