#pragma once
/// \file
/// \brief Outcome of a calibration and the geometry check that every estimator shares.

#include <usbl/calibration/observations.hpp>

#include <cstddef>
#include <string>
#include <string_view>

namespace usbl::calibration {

/// \brief Outcome of an estimator. Anything but ok comes with a message in words.
enum class CalibrationStatus {
  ok,
  too_few_fixes,            ///< not enough usable fixes for the parameters asked for
  single_bearing,           ///< every fix sees the transponder along one line of sight
  straight_below,           ///< every fix sees the transponder straight below the array
  no_surveyed_transponder,  ///< the method needs a surveyed transponder and there is none
  no_dual_transponder,      ///< the paper's roll step needs two transponders seen in the same ping
  unobservable,             ///< the track cannot separate some parameters (named in the message)
  not_converged,            ///< the iteration limit was reached (the last estimate is returned)
};

[[nodiscard]] std::string_view to_string(CalibrationStatus status);

/// \brief Result of assess_geometry().
struct GeometryAssessment {
  CalibrationStatus status = CalibrationStatus::ok;
  std::string message;  ///< empty when ok
  /// Angular spread of the lines of sight: sqrt of the middle eigenvalue of the direction
  /// scatter matrix (about the spread in rad of the narrowest direction).
  double direction_spread_rad = 0.0;
};

/// \brief Settings of assess_geometry().
struct GeometryCheckOptions {
  std::size_t min_fixes = 10;
  /// Below this spread of the lines of sight the rotation about the mean line is not
  /// separable (0.2 deg: with 1e-4..3e-4 direction noise the rotation would be poorly determined).
  double min_direction_spread_rad = 3.5e-3;
  /// A mean line of sight within this angle of the array's -z axis is "straight below".
  double straight_below_rad = 0.1745;
  bool use_predictions = true;  ///< directions from P^B (surveyed) rather than the observed P^U
};

/// \brief Checks the number of fixes and the spread of the lines of sight, and says in words
/// which installation angle the data cannot separate. Throws std::invalid_argument on bad options.
[[nodiscard]] GeometryAssessment assess_geometry(const ObservationSet& set, const GeometryCheckOptions& options = {});

}  // namespace usbl::calibration
