// Calibration from Python: calibration::run_calibration, the same call as `usbl calibrate`, so
// the settings, checks, messages and report values are the program's.
#include "bindings.hpp"
#include "convert.hpp"

#include <usbl/calibration/calibration_run.hpp>
#include <usbl/core/errors.hpp>
#include <usbl/core/json.hpp>
#include <usbl/core/units.hpp>

#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include <cmath>
#include <optional>

namespace usbl::python {

using namespace pybind11::literals;
using core::rad_to_deg;

namespace {

using CalibrateOptions = calibration::CalibrationOptionValues;

/// Correlations of the estimated parameters (covariance normalised), in parameter_names order.
Eigen::MatrixXd correlation(const Eigen::MatrixXd& covariance) {
  if (covariance.size() == 0) return covariance;
  const Eigen::VectorXd s = covariance.diagonal().cwiseSqrt();
  return covariance.cwiseQuotient(s * s.transpose());
}

/// What the JSON report cannot hold as arrays: the least-squares covariance, correlations and
/// inliers, the paper method's increments per iteration, Wahba's singular values.
void add_arrays(py::dict& methods, const calibration::CalibrationRun& run) {
  const auto& lsq = run.lsq;
  if (methods.contains("lsq") && lsq.covariance.size() > 0) {
    py::dict d = methods["lsq"];
    d["parameter_names"] = lsq.parameter_names;
    d["covariance"] = lsq.covariance;
    d["correlation"] = correlation(lsq.covariance);
    py::array_t<bool> inlier(static_cast<py::ssize_t>(lsq.inlier.size()));
    auto flags = inlier.mutable_unchecked<1>();
    for (std::size_t k = 0; k < lsq.inlier.size(); ++k) flags(static_cast<py::ssize_t>(k)) = lsq.inlier[k];
    d["inlier"] = inlier;
  }
  if (methods.contains("paper")) {
    std::vector<double> roll, pitch, heading;
    for (const auto& it : run.paper.iterations) {
      roll.push_back(rad_to_deg(it.roll_increment_rad));
      pitch.push_back(rad_to_deg(it.pitch_increment_rad));
      heading.push_back(rad_to_deg(it.heading_increment_rad));
    }
    py::dict increments;  // Table 5: one entry per iteration
    increments["roll_increment_deg"] = to_array(roll);
    increments["pitch_increment_deg"] = to_array(pitch);
    increments["heading_increment_deg"] = to_array(heading);
    py::dict d = methods["paper"];
    d["increments"] = increments;
  }
  if (methods.contains("wahba")) {
    py::dict d = methods["wahba"];
    d["singular_values"] = Eigen::Vector3d(run.wahba.singular_values);
    d["C_array_from_vessel"] = Eigen::Matrix3d(run.wahba.C_array_from_vessel);
  }
}

py::dict calibrate(const py::object& config_value, const py::object& fixes_value, const py::object& navigation_value,
                   const CalibrateOptions& o) {
  const auto request = calibration::request_from_options(o);
  const auto config = to_config(config_value);
  const auto navigation = to_navigation(navigation_value);
  const auto fixes = to_fixes(fixes_value);
  const std::string fixes_name = is_path_like(fixes_value) ? to_path(fixes_value).string() : "<fixes>";
  const std::string nav_name = is_path_like(navigation_value) ? to_path(navigation_value).string() : "<navigation>";
  calibration::CalibrationRun run;
  std::string report_text;
  {
    const py::gil_scoped_release release;
    run = calibration::run_calibration(config, navigation, fixes, request);
    if (run.status == calibration::CalibrationRunStatus::ok) {
      report_text = core::json_text(calibration::calibration_report_json(run));
    }
  }
  if (run.status != calibration::CalibrationRunStatus::ok) {
    throw core::InputError(calibration::run_failure_message(run, config.source, fixes_name, nav_name));
  }
  // The report's keys and values are the program's own: its JSON, read back by Python.
  py::dict report = py::module_::import("json").attr("loads")(report_text);
  py::dict methods = report["methods"];
  add_arrays(methods, run);
  return report;
}

}  // namespace

void bind_calibration(py::module_& m) {
  m.def(
      "calibrate",
      [](const py::object& config, const py::object& fixes, const py::object& navigation, const std::string& method,
         bool estimate_transponder, bool estimate_range_scale, bool estimate_lever_arm, const std::string& loss,
         double direction_sigma, const std::string& direction_noise, double direction_sigma_floor, double range_sigma_m,
         double rtk_horizontal_sigma_m, double rtk_vertical_sigma_m, double rtk_correlation_time_s,
         double rejection_sigmas, std::optional<double> max_nav_gap_s, std::size_t min_fixes, bool estimate_noise) {
        CalibrateOptions o;
        o.method = method;
        o.estimate_transponder = estimate_transponder;
        o.estimate_range_scale = estimate_range_scale;
        o.estimate_lever_arm = estimate_lever_arm;
        o.loss = loss;
        o.direction_sigma = direction_sigma;
        o.direction_noise = direction_noise;
        o.direction_sigma_floor = direction_sigma_floor;
        o.range_sigma_m = range_sigma_m;
        o.rtk_horizontal_sigma_m = rtk_horizontal_sigma_m;
        o.rtk_vertical_sigma_m = rtk_vertical_sigma_m;
        o.rtk_correlation_time_s = rtk_correlation_time_s;
        o.rejection_sigmas = rejection_sigmas;
        o.max_nav_gap_s = max_nav_gap_s;
        o.min_fixes = min_fixes;
        o.estimate_noise = estimate_noise;
        return calibrate(config, fixes, navigation, o);
      },
      "config"_a, "fixes"_a, "navigation"_a, py::kw_only(), "method"_a = "lsq", "estimate_transponder"_a = false,
      "estimate_range_scale"_a = false, "estimate_lever_arm"_a = false, "loss"_a = "huber", "direction_sigma"_a = 2e-4,
      "direction_noise"_a = "snr", "direction_sigma_floor"_a = 1e-5, "range_sigma_m"_a = 0.01,
      "rtk_horizontal_sigma_m"_a = 0.01, "rtk_vertical_sigma_m"_a = 0.02, "rtk_correlation_time_s"_a = 0.0,
      "rejection_sigmas"_a = 5.0, "max_nav_gap_s"_a = py::none(), "min_fixes"_a = 10, "estimate_noise"_a = true,
      R"doc(Installation angles from fixes, navigation and surveyed transponders, as `usbl calibrate`.

All three estimators run (paper: the paper's incremental method; wahba: closed form; lsq: joint
least squares); `method` picks the one reported at the top level. config: Config, dict or path;
fixes: dict of arrays (process(), read_fixes()) or fixes CSV path; navigation: dict of arrays or
navigation CSV path. The keyword options are the program's (--direction-sigma ...): sigmas are
1-sigma (direction cosines unitless, ranges and RTK positions m), rtk_correlation_time_s and
max_nav_gap_s in s (max_nav_gap_s None: the configuration's, 0: no limit). The lsq sigmas are
priors of the noise estimated from the residuals (methods.lsq.noise_groups) unless
estimate_noise=False (--no-estimate-noise).

Returns a dict with the report's keys: heading_deg, pitch_deg, roll_deg and their sigma_*_deg,
fixes_used, fixes_rejected, horizontal_error_m {before_rms, after_rms (m), reference},
fixes_total, fixes_not_ok, fixes_outside_navigation, and methods {paper, wahba, lsq} with each
status, message, angles, sigmas and diagnostics (paper: Table 5 increments per iteration; wahba:
singular values; lsq: parameter_names, covariance, correlation, posterior_variance_factor,
inlier per observation, lever arm, range scale, transponder positions). Releases the GIL.
Raises ValueError with the program's message when the data or the chosen method fail.)doc");
}

}  // namespace usbl::python
