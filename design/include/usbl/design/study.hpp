#pragma once
/// \file
/// \brief The whole design study: every array x every reply, analytic figures on the SNR grid
/// at every target, the Monte Carlo through the real chain at the first target's direction,
/// and the recommended candidate.

#include <usbl/design/analysis.hpp>
#include <usbl/design/design_spec.hpp>
#include <usbl/design/monte_carlo.hpp>

#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace usbl::design {

/// \brief Monte Carlo figures mapped to one target: the measured cosine covariance scaled to
/// the target's range (the cosine errors of the phase fit do not depend on the direction).
struct MonteCarloAtTarget {
  double horizontal_rms_m = 0.0;
  double vertical_rms_m = 0.0;
};

/// \brief Everything computed for one candidate.
struct CandidateResult {
  std::string array_name;
  std::string reply_name;
  int element_count = 0;
  double max_baseline_m = 0.0;
  double centre_frequency_hz = 0.0;
  double wavelength_m = 0.0;
  double rms_bandwidth_hz = 0.0;
  double baseline_over_wavelength = 0.0;             ///< longest baseline / carrier wavelength
  double min_slip_cosine = 0.0;                      ///< CycleErrorModel::min_slip_cosine()
  std::vector<std::vector<PointAnalysis>> analytic;  ///< [target][snr index of DesignSpec::snr_db]
  std::vector<PointAnalysis> at_design_snr;          ///< [target]
  std::vector<MonteCarloPoint> monte_carlo;          ///< [MonteCarloSpec::snr_db index], the front end as configured
  std::vector<MonteCarloPoint> monte_carlo_best;     ///< the same pings, decision margin 0 (best candidate taken)
  std::vector<PointAnalysis> analytic_at_mc_snr;     ///< first target, at each Monte Carlo SNR
  std::vector<std::vector<PointAnalysis>> analytic_at_mc_snr_by_target;  ///< [target][mc snr]
  std::vector<std::vector<MonteCarloAtTarget>> monte_carlo_at_target;    ///< [target][mc snr]
  double worst_wrong_cycle_at_design = 0.0;  ///< max over targets of the analytic wrong_best
  bool eligible = false;                     ///< within the limit by the model and, if run there, the Monte Carlo
  /// The model accepts the candidate, but the Monte Carlo at the design SNR found more wrong
  /// cycles (margin 0) than the limit allows within its counting error: the chain overrules it.
  bool monte_carlo_contradicts = false;
};

/// \brief The study's answer.
struct StudyResult {
  std::vector<CandidateResult> candidates;  ///< array-major: arrays[0] x replies..., arrays[1] x ...
  std::optional<std::size_t> recommended;
  std::string reason;  ///< why that candidate, or why none
};

/// \brief Runs a checked DesignSpec.
class DesignStudy {
 public:
  /// \brief Throws std::invalid_argument when the spec is invalid (validate()).
  explicit DesignStudy(DesignSpec spec);

  /// \brief `progress(done, total)` is called after each candidate (optional).
  [[nodiscard]] StudyResult run(const std::function<void(std::size_t, std::size_t)>& progress = {}) const;

  [[nodiscard]] const DesignSpec& spec() const { return spec_; }

 private:
  DesignSpec spec_;
};

/// \brief The recommendation rule on computed candidates (also used by tests): among those
/// whose worst analytic wrong-cycle probability (wrong_best) at the design SNR is at most the limit, the
/// smallest budget bearing error at the first target. A candidate whose Monte Carlo at the
/// design SNR counts more wrong cycles (margin 0) than `limit n + 3 sqrt(limit n) + 1` of its n
/// pings is not eligible either (the real chain overrules the model, e.g. below the envelope's
/// threshold SNR). Sets `eligible` and `monte_carlo_contradicts` on each candidate.
void recommend(StudyResult& result, const RecommendationSpec& rule);

}  // namespace usbl::design
