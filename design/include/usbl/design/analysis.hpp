#pragma once
/// \file
/// \brief Analytic accuracy of one candidate (array + reply) at one SNR and target: the
/// error budget (paper Eq. 21-31, generalised to any planar or 3-D array and to the vertical), the
/// Cramer-Rao bound, and the probability that the front end's cycle search picks a wrong
/// integer vector (derivation in docs/geometry.md).
///
/// Measurement model (the front end's, positioning/ping_processor.hpp): each element gives a
/// carrier phase with std 1/sqrt(2 SNR) and an envelope arrival with std
/// `envelope_timing_factor / (2 pi B_rms sqrt(2 SNR))`; SNR is the post-matched-filter E/N0
/// of one element. The direction is the least-squares fit of the unwrapped phases; the range
/// uses the mean envelope arrival.
///
/// Wrong cycle: for an integer slip dn (element 0 fixed) the chi-square of
/// array::CycleResolver changes by D = a + q + noise, with a = |P_perp 2 pi dn|^2 / s_phi^2 (phase
/// inconsistency), q = v' I_c v (v = direction shift, I_c = the coarse information the
/// resolver assumes), and Var(D) = 4 s_true^2 |P_perp 2 pi dn|^2 / s_phi^4 + 4 v' I_c (C_coarse +
/// C_fine) I_c v (true covariances). The resolver reports the slip when D <= -margin and gives
/// up (ambiguous) when |D| < margin; summing Phi((-margin - mu)/sd) (resp. Phi((margin - mu)/sd))
/// over every slip whose direction stays inside the unit circle is the union bound, tight
/// when the probability is small and capped at 1. A 3-D array's slips move u itself (dn
/// over 3 measured axes) and add the resolver's |u| = 1 term, (|u + v| - 1)^2 / var(|u|), to
/// a (its variance 4x that times s_true^2 / s_phi^2, like a). The slips run over |dn_i| <= ceil(2 k |p_i - p_0| /
/// 2 pi), everything the resolver can reach inside the visible region (trimmed above 300 000 slips). With margin 0,
/// Phi(-mu/sd) is the chance that the best candidate is wrong: for the cross, whose nearest phase-consistent slips are
/// the diagonal ones (+-lambda/d, +-lambda/d), this is about 4 Q(lambda/(d sqrt(2) sigma_cos_coarse)).

#include <usbl/array/geometry.hpp>
#include <usbl/design/design_spec.hpp>
#include <usbl/dsp/replica.hpp>
#include <usbl/dsp/reply.hpp>

#include <Eigen/Core>

namespace usbl::design {

/// \brief Cramer-Rao bound of an envelope (time-of-arrival) estimate with unknown phase:
/// 1 / (2 pi B_rms sqrt(2 SNR)), SNR linear E/N0.
[[nodiscard]] double envelope_timing_crb_s(double rms_bandwidth_hz, double snr_linear);

/// \brief Probabilities of the cycle search's outcomes other than "right".
struct CycleErrorProbability {
  /// The best-scoring integer vector is wrong (decision margin 0): the wrong-cycle
  /// probability of the design, falling with SNR and rising with baseline/wavelength.
  double wrong_best = 0.0;
  /// With the front end's margin: a wrong vector reported as resolved (an upper bound; at low
  /// SNR the search calls these ambiguous instead).
  double wrong = 0.0;
  double unresolved = 0.0;  ///< with the margin: wrong or ambiguous (the fix is lost or wrong)
};

/// \brief Noise levels that enter the cycle search: what is true and what the resolver assumes.
struct CycleNoise {
  double phase_sigma_true_rad = 0.0;
  double phase_sigma_assumed_rad = 0.0;
  double arrival_sigma_true_s = 0.0;
  double arrival_sigma_assumed_s = 0.0;
  double decision_margin = 13.815510557964274;
};

/// \brief Wrong-cycle model of array::CycleResolver for one geometry and carrier.
class CycleErrorModel {
 public:
  /// \brief Throws std::invalid_argument for a non-positive frequency or sound speed.
  CycleErrorModel(const array::ArrayGeometry& geometry, double frequency_hz, double sound_speed_mps);

  /// \brief Union-bound probabilities for a transponder in direction `u_array` (unit, U).
  /// Throws std::invalid_argument when a sigma is not positive.
  [[nodiscard]] CycleErrorProbability probability(const Eigen::Ref<const Eigen::Vector3d>& u_array,
                                                  const CycleNoise& noise) const;

  /// \brief Smallest change of (cos_x, cos_y) that any integer slip causes: fixes whose direction
  /// error exceeds half of it have a wrong cycle.
  [[nodiscard]] double min_slip_cosine() const { return min_slip_cosine_; }
  /// \brief Number of slips the union bound runs over.
  [[nodiscard]] std::size_t slip_count() const { return slips_.size(); }

 private:
  struct Slip {
    Eigen::VectorXd shift_cosines;  // v: (cos_x, cos_y) shift, planar; u's shift before normalising, 3-D
    double residual_sq_rad2 = 0.0;  // |P_perp 2 pi dn|^2
    bool moves_direction = true;
  };
  array::ArrayGeometry geometry_;
  int dims_ = 2;                 // measured axes of u: x, y (planar) or x, y, z (3-D)
  Eigen::MatrixXd fine_gain_;    // G_u G_u^T (times sigma_phi^2 = fine covariance)
  Eigen::MatrixXd coarse_gain_;  // (A^T A)^-1 lower-right (times sigma_t^2 = coarse covariance)
  std::vector<Slip> slips_;
  double min_slip_cosine_ = 0.0;
};

/// \brief Analytic figures of one candidate at one SNR and one target. Standard deviations
/// are 1-sigma; "bearing" is the rms angle between the estimated and true direction.
struct PointAnalysis {
  double snr_db = 0.0;
  double sigma_cos_x_noise = 0.0;  ///< receiver noise only, the front end's estimator
  double sigma_cos_y_noise = 0.0;
  double bearing_std_noise_deg = 0.0;   ///< receiver noise only
  double bearing_std_budget_deg = 0.0;  ///< receiver noise + the error sources (Eq. 31 generalised)
  double bearing_std_crb_deg = 0.0;     ///< Cramer-Rao bound (receiver noise only)
  double range_std_m = 0.0;             ///< budget: timing error, envelope noise, sound speed
  double horizontal_std_m = 0.0;        ///< budget, rms horizontal radial error
  double vertical_std_m = 0.0;          ///< budget
  double horizontal_std_noise_m = 0.0;  ///< receiver noise only (what the Monte Carlo measures)
  double vertical_std_noise_m = 0.0;
  double horizontal_std_crb_m = 0.0;  ///< bound: direction CRB and envelope-timing CRB
  double vertical_std_crb_m = 0.0;
  /// Eq. 31 as printed, per axis, as a fraction of the slant range (NaN unless the array is
  /// the paper's cross), and R * sqrt(dx^2 + dy^2).
  double eq31_relative_x = 0.0;
  double eq31_relative_y = 0.0;
  double eq31_horizontal_m = 0.0;
  double envelope_timing_std_s = 0.0;  ///< per element, as modelled
  CycleErrorProbability cycle;
};

/// \brief The analytic model of one candidate; set-up once, then analyse() per SNR and target.
class CandidateAnalyzer {
 public:
  /// \brief Throws std::invalid_argument for an invalid reply, sound speed, error sources or
  /// front-end model.
  CandidateAnalyzer(const array::ArrayGeometry& geometry, const dsp::ReplySpec& reply, double sound_speed_mps,
                    const ErrorSources& errors, const FrontEndModel& front_end);

  [[nodiscard]] PointAnalysis analyse(double snr_db, const TargetSpec& target) const;

  [[nodiscard]] const CycleErrorModel& cycle_model() const { return cycle_model_; }
  [[nodiscard]] double centre_frequency_hz() const { return reply_.centre_frequency_hz(); }
  [[nodiscard]] double rms_bandwidth_hz() const { return moments_.rms_bandwidth_hz; }
  [[nodiscard]] double rms_frequency_hz() const { return moments_.rms_frequency_hz; }
  [[nodiscard]] double wavelength_m() const { return sound_speed_mps_ / reply_.centre_frequency_hz(); }
  [[nodiscard]] const array::ArrayGeometry& geometry() const { return geometry_; }

 private:
  array::ArrayGeometry geometry_;
  dsp::ReplySpec reply_;
  double sound_speed_mps_;
  ErrorSources errors_;
  FrontEndModel front_end_;
  dsp::WaveformMoments moments_;
  CycleErrorModel cycle_model_;
};

}  // namespace usbl::design
