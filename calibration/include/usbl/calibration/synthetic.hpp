#pragma once
/// \file
/// \brief Geometric fix generator for the validation program, the tests and the benchmark.
///
/// A vessel sails a meandering track (all bearings, changing distance, heading along the
/// track with yaw, roll and pitch motion) over transponders at surveyed positions; each ping
/// gives one fix per transponder. The forward model is the project's own convention:
/// `P^U = C_B^U (C_G^B (P_T^G - p^G) - l^B)` with the true installation, then the front end's
/// errors (direction cosines, slant range) and the navigation's RTK errors. The pose at t_rx is
/// used for the whole ping (the calibration uses the navigation at t_rx too).

#include <usbl/io/config.hpp>
#include <usbl/positioning/fixes.hpp>
#include <usbl/positioning/frames.hpp>
#include <usbl/positioning/navigation.hpp>
#include <usbl/positioning/rotations.hpp>

#include <Eigen/Core>
#include <cstdint>
#include <vector>

namespace usbl::calibration {

/// \brief Scenario of the paper's Section V by default (2 deg each, d = 0.3 m, two
/// transponders at 10 m and 11 m, 3500 pings, RTK +-(10 mm + 1 ppm D) / +-(20 mm + 1 ppm D)).
struct SyntheticScenarioConfig {
  positioning::InstallationAngles true_angles{0.034906585039886591, 0.034906585039886591, 0.034906585039886591};
  Eigen::Vector3d lever_arm_vessel_m{0.4, 1.2, -1.5};
  std::vector<Eigen::Vector3d> transponders_local_m{{0.02, 0.08, -10.0}, {0.02, 0.08, -11.0}};
  bool surveyed = true;              ///< write the positions into the configuration
  std::size_t pings = 3500;
  double ping_interval_s = 1.0;
  double sound_speed_mps = 1500.0;
  double carrier_hz = 25000.0;       ///< for the cycle-slip outliers (lambda / d)
  double element_spacing_m = 0.3;    ///< diagonal spacing d of the cross
  double track_min_radius_m = 10.0;  ///< horizontal distance range of the meander
  double track_max_radius_m = 100.0;
  double roll_motion_deg = 3.0;      ///< vessel roll amplitude
  double pitch_motion_deg = 1.5;     ///< vessel pitch amplitude
  double direction_cosine_sigma = 2e-4;
  double slant_range_sigma_m = 0.005;
  double range_scale = 1.0;          ///< true k: observed range = k * true range
  double rtk_horizontal_sigma_m = 0.010;
  double rtk_vertical_sigma_m = 0.020;
  double rtk_ppm = 1e-6;
  double rtk_base_distance_m = 1000.0;  ///< D = base distance + horizontal distance from the origin
  /// 0: one navigation record at each fix's arrival time with its own RTK error, so the two
  /// transponders of a ping have independent errors. > 0: records on this grid (s), each with
  /// its own error, as a receiver gives them; a fix interpolates between the two around its
  /// arrival, so the fixes of one ping (1.3 ms apart) share nearly all of their error.
  double navigation_record_interval_s = 0.0;
  double outlier_fraction = 0.0;     ///< fixes replaced by cycle slips or multipath
  /// Nominal mounting of the array (true_angles is the misalignment on top of it); fixes on
  /// the far side of the array plane from its target half-space are reported degenerate.
  positioning::Mounting mounting{};
};

/// \brief What the generator produces: the configuration (installation angles zero, lever arm
/// as configured), the navigation records and the fixes, as `usbl process` would give them.
struct SyntheticData {
  io::SystemConfig config;
  std::vector<positioning::NavRecord> navigation;
  std::vector<positioning::Fix> fixes;
  std::vector<bool> outlier;  ///< per fix: replaced by an outlier
};

/// \brief The generator.
class SyntheticScenario {
 public:
  /// \brief Throws std::invalid_argument naming the bad value.
  explicit SyntheticScenario(SyntheticScenarioConfig config);
  [[nodiscard]] SyntheticData generate(std::uint64_t seed) const;
  [[nodiscard]] const SyntheticScenarioConfig& config() const { return config_; }

 private:
  SyntheticScenarioConfig config_;
};

}  // namespace usbl::calibration
