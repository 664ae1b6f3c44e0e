usbl_add_gtest(test_design
  SOURCES test_design_spec.cpp test_analysis.cpp test_monte_carlo.cpp test_study.cpp
  DEPENDS usbl::design)
