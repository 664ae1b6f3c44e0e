#include <usbl/calibration/noise_model.hpp>
#include <usbl/calibration/observations.hpp>
#include <usbl/calibration/reference_track.hpp>
#include <usbl/io/config.hpp>
#include <usbl/ocean/sound_profile.hpp>
#include <usbl/positioning/fixes.hpp>
#include <usbl/positioning/frames.hpp>
#include <usbl/positioning/navigation.hpp>
#include <usbl/positioning/rotations.hpp>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace usbl::calibration {

std::size_t ObservationSet::predicted_count() const {
  std::size_t n = 0;
  for (const auto& o : observations) n += o.has_prediction ? 1U : 0U;
  return n;
}

AcousticMeasurement measurement_from_p_array(const Eigen::Ref<const Eigen::Vector3d>& p_array_m) {
  AcousticMeasurement m;
  m.range_at_rx_m = p_array_m.norm();
  if (m.range_at_rx_m > 0.0) {
    m.cos_x = p_array_m.x() / m.range_at_rx_m;
    m.cos_y = p_array_m.y() / m.range_at_rx_m;
  }
  return m;
}

AcousticMeasurement acoustic_measurement(const Observation& observation) {
  return observation.measured ? *observation.measured : measurement_from_p_array(observation.p_array_m);
}

Eigen::Vector3d predicted_p_vessel_m(const Eigen::Ref<const Eigen::Matrix3d>& C_local_from_vessel,
                                     const Eigen::Ref<const Eigen::Vector3d>& origin_local_m,
                                     const Eigen::Ref<const Eigen::Vector3d>& transponder_local_m,
                                     const Eigen::Ref<const Eigen::Vector3d>& lever_arm_vessel_m) {
  return C_local_from_vessel.transpose() * (transponder_local_m - origin_local_m) - lever_arm_vessel_m;
}

namespace {

// With a sound-velocity profile: the observation in the straight-equivalent form and its
// ray-traced prediction. False, with the message, when the fix was not made through this
// profile.
bool ray_traced_observation(const io::SystemConfig& config, ObservationSet& set, const positioning::Fix& fix,
                            const positioning::VesselPose& pose, const std::optional<Eigen::Vector3d>& surveyed,
                            AcousticMeasurement measured, Observation& o, std::string* message) {
  const double c_mps = config.sound_speed_mps;
  // Straight-equivalent form (header): the arrival direction from the cosines, the
  // one-way time from tracing that ray to the fix's depth with the configured installation,
  // as `usbl process` did. A miss means the fix was not made through this profile.
  const double horizontal_sq = measured.cos_x * measured.cos_x + measured.cos_y * measured.cos_y;
  const Eigen::Vector3d u_array(measured.cos_x, measured.cos_y, -std::sqrt(std::max(0.0, 1.0 - horizontal_sq)));
  const auto ray = ocean::ray_time_to_position(*set.sound_velocity, pose, config.installation, u_array, o.p_array_m);
  const double range_m = o.p_array_m.norm();
  // The fixes file holds positions to about 1e-9 relative; 1 mm + 1e-5 R is far above that
  // and far below any bending that matters (metres at a few hundred metres).
  if (!ray || ray->horizontal_miss_m > 1e-3 + 1e-5 * range_m) {
    std::ostringstream m;
    m << "ping " << fix.ping << ", transponder " << fix.transponder << ": the fix's position is not the ray "
      << "traced through " << set.sound_velocity->profile_csv;
    if (ray) m << " (horizontal miss " << ray->horizontal_miss_m << " m)";
    m << "; process the recording with this configuration (sound_velocity block) and navigation, "
         "or calibrate with a configuration without sound_velocity";
    *message = m.str();
    return false;
  }
  o.p_array_m = u_array * (c_mps * ray->one_way_time_s);
  measured.range_at_rx_m = c_mps * ray->one_way_time_s;
  o.measured = measured;
  if (surveyed) {
    const Eigen::Vector3d centre_local_m =
        o.origin_local_m + o.C_local_from_vessel * config.installation.lever_arm_vessel_m;
    const auto predicted = ocean::predict_arrival(*set.sound_velocity, centre_local_m, *surveyed);
    if (predicted) {
      o.has_prediction = true;
      o.p_vessel_m =
          o.C_local_from_vessel.transpose() * predicted->u_arrival_local * (c_mps * predicted->one_way_time_s);
    } else {
      ++set.fixes_without_eigenray;
    }
  }
  return true;
}

// A moving reference's position at its reply time, from the vessel's pose at t_tx (the
// interrogation leaves the acoustic centre then); the pose at t_rx when the navigation does
// not reach back to t_tx. False when the reply falls outside the track.
bool predict_moving_reference(const io::SystemConfig& config, const io::TransponderConfig& tc,
                              const positioning::Navigation& navigation, const positioning::Fix& fix,
                              const positioning::VesselPose& pose_at_rx, const ObservationOptions& options,
                              Observation& o) {
  const auto pose_at_tx = navigation.pose_at(fix.t_tx_s, options.max_nav_gap_s);
  const positioning::VesselPose& pose = pose_at_tx ? *pose_at_tx : pose_at_rx;
  const Eigen::Vector3d centre_local_m =
      pose.origin_local_m + positioning::C_local_from_vessel(pose.attitude) * config.installation.lever_arm_vessel_m;
  const auto reply = predict_reply(*tc.track, tc.track_offset_m, tc.turnaround_s, fix.t_tx_s, centre_local_m,
                                   config.sound_speed_mps, options.max_nav_gap_s);
  if (!reply) return false;
  o.reference_local_m = reply->p_local_m;
  o.reference_covariance_local = reply->covariance_local;
  o.reference_variance_factor = reply->variance_factor;
  return true;
}

// What was skipped, in words: fixes outside the navigation and fixes without an eigenray.
std::string skipped_note(const ObservationSet& set, const positioning::Navigation& navigation,
                         const ObservationOptions& options, const std::optional<double>& first_outside_s) {
  std::ostringstream note;
  if (set.fixes_outside_navigation > 0) {
    note << set.fixes_outside_navigation << " ok fixes skipped: t_rx outside the navigation ("
         << navigation.first_time_s() << " .. " << navigation.last_time_s() << " s";
    if (options.max_nav_gap_s) note << ", or in a gap over " << *options.max_nav_gap_s << " s";
    note << "; first at t_rx = " << *first_outside_s << " s)";
  }
  if (set.fixes_outside_track > 0) {
    if (note.tellp() > 0) note << "; ";
    note << set.fixes_outside_track << " fixes of moving references skipped: the reply time is outside the track_csv";
  }
  if (set.fixes_without_eigenray > 0) {
    if (note.tellp() > 0) note << "; ";
    note << set.fixes_without_eigenray << " fixes have no prediction: no downward ray through "
         << set.sound_velocity->profile_csv << " reaches the surveyed transponder from the array";
  }
  if (set.fixes_excluded.total() > 0) {
    if (note.tellp() > 0) note << "; ";
    note << set.fixes_excluded.summary();
  }
  return note.str();
}

void check_options(const ObservationOptions& options) {
  if (options.min_fixes == 0) throw std::invalid_argument("ObservationOptions.min_fixes must be >= 1, got 0");
  if (!(options.direction_sigma_floor >= 0.0) || !std::isfinite(options.direction_sigma_floor)) {
    throw std::invalid_argument("ObservationOptions.direction_sigma_floor must be finite and >= 0, got " +
                                std::to_string(options.direction_sigma_floor));
  }
}

// The set before any fix: the configuration's transponders, installation and water.
ObservationSet empty_observation_set(const io::SystemConfig& config, std::size_t fixes_total) {
  ObservationSet set;
  set.installation = config.installation;
  for (const auto& t : config.transponders) {
    set.transponder_ids.push_back(t.id);
    set.transponder_positions_local_m.push_back(t.position_local_m);
    set.transponder_moving.push_back(t.track.has_value());
  }
  set.fixes_total = fixes_total;
  set.sound_velocity = config.sound_velocity;
  set.sound_speed_mps = config.sound_speed_mps;
  set.observations.reserve(fixes_total);
  return set;
}

// Per transponder, the direction-cosine sigma at 0 dB SNR; empty unless each fix's sigma is
// to come from its SNR.
std::vector<double> direction_sigmas_at_0_db(const io::SystemConfig& config, const ObservationOptions& options) {
  std::vector<double> sigma_at_0_db;
  if (options.direction_sigma_from_snr) {
    for (const auto& t : config.transponders) {
      sigma_at_0_db.push_back(direction_cosine_sigma_from_snr(
          config.elements_array_m, config.sound_speed_mps / t.reply.centre_frequency_hz(), 0.0));
    }
  }
  return sigma_at_0_db;
}

// An ok fix of transponder `index` with its navigation: the measurement, its weight and the
// pose at t_rx; the prediction is added by the caller.
Observation measured_observation(const positioning::Fix& fix, std::size_t index,
                                 const positioning::Navigation& navigation,
                                 const positioning::Navigation::Bracket& bracket, const positioning::VesselPose& pose,
                                 const std::vector<double>& sigma_at_0_db, const ObservationOptions& options,
                                 ObservationSet& set) {
  Observation o;
  o.ping = fix.ping;
  o.transponder_index = index;
  o.t_rx_s = *fix.t_rx_s;
  o.p_array_m = *fix.p_array_m;
  // The measured cosines as the front end wrote them; the range is |P^U|, the range at t_rx
  // that the position uses (slant_range_m is the mean of the two legs, Eq. 10, which differs
  // from it when the front end corrects for the vessel's motion between the legs).
  AcousticMeasurement measured = measurement_from_p_array(o.p_array_m);
  if (fix.cos_x && fix.cos_y) {
    measured.cos_x = *fix.cos_x;
    measured.cos_y = *fix.cos_y;
  }
  o.measured = measured;
  if (options.direction_sigma_from_snr && fix.snr_db && std::isfinite(*fix.snr_db)) {
    // sigma scales as 10^(-snr_db / 20) from its 0 dB value.
    const double s_snr = sigma_at_0_db[index] * std::pow(10.0, -*fix.snr_db / 20.0);
    o.direction_cosine_sigma = std::hypot(s_snr, options.direction_sigma_floor);
    ++set.fixes_with_snr_sigma;
  }
  o.nav_record = bracket.lower;
  o.nav_record_time_s = navigation.records()[bracket.lower].time_s;
  o.nav_next_record_time_s = navigation.records()[bracket.lower + 1].time_s;
  o.nav_fraction = bracket.fraction;
  o.C_local_from_vessel = positioning::C_local_from_vessel(pose.attitude);
  o.origin_local_m = pose.origin_local_m;
  o.attitude = pose.attitude;
  return o;
}

std::string too_few_fixes_message(const ObservationSet& set, std::size_t rows, const ObservationOptions& options,
                                  const std::string& note) {
  std::ostringstream m;
  m << "too few usable fixes: " << set.observations.size() << " of " << rows << " rows (at least " << options.min_fixes
    << " needed; " << set.fixes_not_ok << " not ok";
  if (set.fixes_outside_navigation > 0 || set.fixes_excluded.total() > 0 || set.fixes_outside_track > 0) {
    m << "; " << note;
  }
  m << ")";
  return m.str();
}

}  // namespace

ObservationBuildResult build_observations(const io::SystemConfig& config, const positioning::Navigation& navigation,
                                          const std::vector<positioning::Fix>& fixes,
                                          const ObservationOptions& options) {
  check_options(options);
  ObservationBuildResult result;
  result.set = empty_observation_set(config, fixes.size());
  ObservationSet& set = result.set;
  const std::vector<double> sigma_at_0_db = direction_sigmas_at_0_db(config, options);
  std::optional<double> first_outside_s;
  const auto excluded = screen_fixes(fixes, !config.sound_velocity, set.fixes_excluded);
  for (std::size_t row = 0; row < fixes.size(); ++row) {
    const auto& fix = fixes[row];
    const auto index = config.transponder_index(fix.transponder);
    if (!index) {
      result.status = ObservationStatus::unknown_transponder;
      result.message =
          "ping " + std::to_string(fix.ping) + ": transponder '" + fix.transponder + "' is not in the configuration";
      result.set.observations.clear();
      return result;
    }
    if (fix.status != positioning::FixStatus::ok || !fix.t_rx_s || !fix.p_array_m) {
      ++set.fixes_not_ok;
      continue;
    }
    if (excluded[row]) continue;
    const auto bracket = navigation.bracket_at(*fix.t_rx_s, options.max_nav_gap_s);
    if (!bracket) {
      if (!first_outside_s) first_outside_s = *fix.t_rx_s;
      ++set.fixes_outside_navigation;
      continue;
    }
    const positioning::VesselPose pose = navigation.pose_in(*bracket);
    Observation o = measured_observation(fix, *index, navigation, *bracket, pose, sigma_at_0_db, options, set);
    std::optional<Eigen::Vector3d> surveyed = set.transponder_positions_local_m[*index];
    if (set.transponder_moving[*index]) {
      if (!predict_moving_reference(config, config.transponders[*index], navigation, fix, pose, options, o)) {
        ++set.fixes_outside_track;
        continue;
      }
      surveyed = o.reference_local_m;
    }
    if (set.sound_velocity) {
      std::string message;
      if (!ray_traced_observation(config, set, fix, pose, surveyed, *o.measured, o, &message)) {
        result.status = ObservationStatus::not_ray_traced;
        result.message = message;
        result.set.observations.clear();
        return result;
      }
    } else if (surveyed) {
      o.has_prediction = true;
      o.p_vessel_m = predicted_p_vessel_m(o.C_local_from_vessel, o.origin_local_m, *surveyed,
                                          config.installation.lever_arm_vessel_m);
    }
    set.observations.push_back(o);
  }
  const std::string note = skipped_note(set, navigation, options, first_outside_s);
  if (set.observations.size() < options.min_fixes) {
    result.status = ObservationStatus::too_few_fixes;
    result.message = too_few_fixes_message(set, fixes.size(), options, note);
    return result;
  }
  result.message = note;
  return result;
}

}  // namespace usbl::calibration
