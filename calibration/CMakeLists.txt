# Installation-angle calibration: the paper's incremental method, the closed form
# (Wahba) and the joint least-squares estimator, plus the synthetic fix generator.
usbl_add_library(calibration
  SOURCES
    src/observations.cpp
    src/observability.cpp
    src/noise_model.cpp
    src/evaluation.cpp
    src/paper_method.cpp
    src/wahba.cpp
    src/least_squares.cpp
    src/variance_components.cpp
    src/synthetic.cpp
    src/calibration_run.cpp
    src/calibration_report.cpp
    src/fix_checks.cpp
    src/calibration_summary.cpp
    src/planner.cpp
    src/planner_predict.cpp
    src/planner_report.cpp
    src/reference_track.cpp
  DEPENDS usbl::positioning usbl::ocean usbl::io Eigen3::Eigen)

# The calibration's validation program (built, not run by ctest): tools/calibration_validation.cpp.
if(EXISTS ${PROJECT_SOURCE_DIR}/tools/calibration_validation.cpp)
  add_executable(calibration_validation ${PROJECT_SOURCE_DIR}/tools/calibration_validation.cpp)
  target_link_libraries(calibration_validation PRIVATE usbl::calibration usbl_warnings)
endif()

# The planner's Monte Carlo check (built, not run by ctest): tools/plan_monte_carlo.cpp.
if(EXISTS ${PROJECT_SOURCE_DIR}/tools/plan_monte_carlo.cpp)
  add_executable(plan_monte_carlo ${PROJECT_SOURCE_DIR}/tools/plan_monte_carlo.cpp)
  target_link_libraries(plan_monte_carlo PRIVATE usbl::calibration usbl_warnings)
endif()
