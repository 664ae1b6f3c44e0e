#pragma once
/// \file
/// \brief Calibration observations: per fix, the transponder observed in U and predicted in B.
///
/// For every usable fix the observation pairs the position measured by the array,
/// `P^U` (fixes file x_u_m, y_u_m, z_u_m), and the measurement behind it (cos_x, cos_y and
/// the range |P^U|), with the vessel pose at `t_rx` and, when the
/// transponder is surveyed, the prediction `P^B = C_G^B (P_T^G - p_vessel^G) - l^B`
/// (conventions.md, last section). With the true installation, `P^U = C_B^U P^B`.
///
/// With a sound-velocity profile in the configuration (`sound_velocity:`) the sound does not
/// travel along the straight line, and both sides are put in "straight-equivalent" form: the
/// observed `P^U` is the measured arrival direction times `c` x the one-way travel time (the
/// time recovered from the fix's ray-traced position by tracing its ray again), and the
/// predicted `P^B` is the arrival direction of the eigenray from the acoustic centre to the
/// surveyed transponder (rotated to B) times `c` x the eigenray's travel time. The relation
/// `P^U = C_B^U P^B` then holds exactly again, so every estimator works unchanged, and a
/// range scale k stands for the profile scaled by 1/k (a scaled profile has the same ray
/// paths and times divided by the scale). The predictions are then held fixed: the
/// transponder positions and the lever arm are not estimated.

#include <usbl/calibration/fix_checks.hpp>
#include <usbl/io/config.hpp>
#include <usbl/ocean/sound_profile.hpp>
#include <usbl/positioning/fix_geometry.hpp>
#include <usbl/positioning/fixes.hpp>
#include <usbl/positioning/frames.hpp>
#include <usbl/positioning/navigation.hpp>
#include <usbl/positioning/rotations.hpp>

#include <Eigen/Core>
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

namespace usbl::calibration {

/// \brief What the array measured for one fix: the two direction cosines and the range at t_rx.
/// The least-squares estimator forms its residuals in these quantities, where the front end's
/// errors are additive, instead of in `P^U`, whose z = -R sqrt(1 - cx^2 - cy^2) is biased by a
/// term second order in the direction noise.
struct AcousticMeasurement {
  double cos_x = 0.0;          ///< u_x in U (Eq. 14)
  double cos_y = 0.0;          ///< u_y in U (Eq. 15)
  double range_at_rx_m = 0.0;  ///< |P^U|: the range the fix's position uses (at t_rx)
};

/// \brief The measurement behind `p_array_m`: exactly the inverse of positioning::position_array_m()
/// (`|P^U| = R` whatever the cosines' noise, `cos = P^U_xy / R`); no z is computed.
[[nodiscard]] AcousticMeasurement measurement_from_p_array(const Eigen::Ref<const Eigen::Vector3d>& p_array_m);

/// \brief One usable fix.
struct Observation {
  int ping = 0;
  std::size_t transponder_index = 0;           ///< index into ObservationSet::transponder_ids
  double t_rx_s = 0.0;
  Eigen::Vector3d p_array_m = Eigen::Vector3d::Zero();  ///< observed P^U
  /// The fix's cos_x, cos_y and range; absent: measurement_from_p_array(p_array_m).
  std::optional<AcousticMeasurement> measured;
  Eigen::Matrix3d C_local_from_vessel = Eigen::Matrix3d::Identity();  ///< C_B^G at t_rx
  Eigen::Vector3d origin_local_m = Eigen::Vector3d::Zero();           ///< p_vessel^G at t_rx
  positioning::VesselAttitude attitude;                               ///< at t_rx (C_local_from_vessel is made from it)
  /// The navigation records its pose was interpolated from: the earlier one's index and time,
  /// the later one's time and weight (LeastSquaresConfig::navigation_errors).
  std::size_t nav_record = 0;
  double nav_record_time_s = 0.0;
  double nav_next_record_time_s = 0.0;
  double nav_fraction = 0.0;
  /// 1-sigma of each direction cosine of this fix from its SNR (ObservationOptions::
  /// direction_sigma_from_snr); absent: the noise model's fixed value.
  std::optional<double> direction_cosine_sigma;
  /// A moving reference (track_csv): the transducer in G at its reply time
  /// (reference_track.hpp), which the prediction uses in place of a fixed position.
  std::optional<Eigen::Vector3d> reference_local_m;
  /// Its covariance in G from the track's sigma columns; absent: the noise model's RTK
  /// covariance times reference_variance_factor (the interpolation between track records).
  std::optional<Eigen::Matrix3d> reference_covariance_local;
  double reference_variance_factor = 1.0;
  bool has_prediction = false;                           ///< the transponder is surveyed or tracked
  Eigen::Vector3d p_vessel_m = Eigen::Vector3d::Zero();  ///< predicted P^B (configured lever arm)
};

/// \brief The acoustic measurement of an observation (`measured`, else from `p_array_m`).
[[nodiscard]] AcousticMeasurement acoustic_measurement(const Observation& observation);

/// \brief All observations of one calibration run plus what they were built from.
struct ObservationSet {
  std::vector<Observation> observations;
  std::vector<std::string> transponder_ids;                          ///< config order
  std::vector<std::optional<Eigen::Vector3d>> transponder_positions_local_m;  ///< surveyed P_T^G
  positioning::Installation installation;  ///< configured (the starting point)
  std::size_t fixes_total = 0;             ///< rows in the fixes file
  std::size_t fixes_not_ok = 0;            ///< rows whose status is not ok
  std::size_t fixes_outside_navigation = 0;///< ok rows whose t_rx has no navigation
  /// Set when the configuration has a profile: observations and predictions are in the
  /// straight-equivalent form (file comment) and the predictions are held.
  std::optional<ocean::SoundVelocityConfig> sound_velocity;
  double sound_speed_mps = 1500.0;         ///< the configuration's c (the fixes' ranges use it)
  std::size_t fixes_without_eigenray = 0;  ///< surveyed, but no downward ray reaches the transponder
  std::size_t fixes_with_snr_sigma = 0;    ///< observations whose direction sigma is from their SNR
  FixExclusions fixes_excluded;            ///< ok rows that cannot be a measurement (fix_checks.hpp)
  /// Per transponder: a moving reference (track_csv); its position is per observation
  /// (Observation::reference_local_m) and never estimated.
  std::vector<bool> transponder_moving;
  std::size_t fixes_outside_track = 0;  ///< of a moving reference, replying outside its track

  /// \brief Number of observations that carry a prediction (surveyed transponder).
  [[nodiscard]] std::size_t predicted_count() const;
};

/// \brief Predicted P^B of a transponder at P_T^G seen from pose (C_B^G, p^G) with lever arm l^B.
[[nodiscard]] Eigen::Vector3d predicted_p_vessel_m(const Eigen::Ref<const Eigen::Matrix3d>& C_local_from_vessel,
                                                   const Eigen::Ref<const Eigen::Vector3d>& origin_local_m,
                                                   const Eigen::Ref<const Eigen::Vector3d>& transponder_local_m,
                                                   const Eigen::Ref<const Eigen::Vector3d>& lever_arm_vessel_m);

/// \brief Settings of build_observations().
struct ObservationOptions {
  std::size_t min_fixes = 10;          ///< fewer usable fixes than this is too_few_fixes
  std::optional<double> max_nav_gap_s; ///< navigation gap around t_rx beyond which a fix is skipped
  /// Give each fix with an snr_db its own direction-cosine sigma,
  /// sqrt(direction_cosine_sigma_from_snr()^2 + floor^2), instead of one value for all: the
  /// front end's noise grows 8x from 8 m to 70 m on the paper scenario, and a single value
  /// both misweights the fixes and misstates the angles' sigmas.
  bool direction_sigma_from_snr = false;
  /// Added in quadrature to the SNR's sigma: what is not noise (model residuals of the front
  /// end, 5e-6 to 1e-5 on noise-free recordings), and a bound on the weight of one fix.
  double direction_sigma_floor = 1e-5;
};

/// \brief Why observations could not be built.
enum class ObservationStatus {
  ok,
  unknown_transponder,  ///< a fix names a transponder the configuration does not have
  too_few_fixes,        ///< fewer usable fixes than ObservationOptions::min_fixes
  not_ray_traced,       ///< with a profile: a fix's position is not the ray traced through it
};

/// \brief Result of build_observations(); `message` says what is wrong (or notes skipped fixes).
struct ObservationBuildResult {
  ObservationStatus status = ObservationStatus::ok;
  std::string message;
  ObservationSet set;
};

/// \brief Pair the fixes with navigation and the configured transponders. Fixes whose status
/// is not ok are skipped and counted; ok fixes outside the navigation span, and ok fixes that
/// cannot be a measurement (screen_fixes(): repeated, contradictory or impossible rows), are
/// skipped and counted (named in `message`). Throws std::invalid_argument when min_fixes is 0.
[[nodiscard]] ObservationBuildResult build_observations(const io::SystemConfig& config,
                                                        const positioning::Navigation& navigation,
                                                        const std::vector<positioning::Fix>& fixes,
                                                        const ObservationOptions& options = {});

}  // namespace usbl::calibration
