#include <usbl/design/study.hpp>

#include <usbl/array/geometry.hpp>

#include <Eigen/Dense>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace usbl::design {
namespace {

Eigen::Matrix<double, 3, 2> unit_jacobian(const Eigen::Vector3d& u) {
  Eigen::Matrix<double, 3, 2> j;
  j << 1.0, 0.0, 0.0, 1.0, -u.x() / u.z(), -u.y() / u.z();
  return j;
}

std::string short_number(double value, int digits = 3) {
  std::ostringstream out;
  out.precision(digits);
  out << value;
  return out.str();
}

}  // namespace

DesignStudy::DesignStudy(DesignSpec spec) : spec_(std::move(spec)) {
  validate(spec_);
}

StudyResult DesignStudy::run(const std::function<void(std::size_t, std::size_t)>& progress) const {
  StudyResult result;
  const auto& s = spec_;
  const std::size_t total = s.arrays.size() * s.replies.size();
  for (const auto& a : s.arrays) {
    const array::ArrayGeometry geometry(a.elements_array_m);
    for (const auto& r : s.replies) {
      const CandidateAnalyzer analyzer(geometry, r.reply, s.sound_speed_mps, s.errors, s.front_end);
      CandidateResult c;
      c.array_name = a.name;
      c.reply_name = r.name;
      c.element_count = geometry.element_count();
      c.max_baseline_m = geometry.max_baseline_m();
      c.centre_frequency_hz = analyzer.centre_frequency_hz();
      c.wavelength_m = analyzer.wavelength_m();
      c.rms_bandwidth_hz = analyzer.rms_bandwidth_hz();
      c.baseline_over_wavelength = c.max_baseline_m / c.wavelength_m;
      c.min_slip_cosine = analyzer.cycle_model().min_slip_cosine();
      for (const auto& t : s.targets) {
        std::vector<PointAnalysis> row;
        for (const double snr_db : s.snr_db) row.push_back(analyzer.analyse(snr_db, t));
        c.analytic.push_back(std::move(row));
        c.at_design_snr.push_back(analyzer.analyse(s.recommendation.design_snr_db, t));
      }
      if (s.monte_carlo.enabled) {
        MonteCarloSettings ms;
        ms.trials = s.monte_carlo.trials;
        ms.range_m = s.monte_carlo.range_m;
        ms.sample_rate_hz = s.monte_carlo.sample_rate_hz;
        ms.seed = s.monte_carlo.seed;
        ms.wrong_cycle_cosine = 0.5 * c.min_slip_cosine;
        ms.front_end.coarse_sigma_factor = s.front_end.coarse_sigma_factor;
        ms.front_end.cycles.decision_margin = s.front_end.decision_margin;
        ms.with_error_sources = s.monte_carlo.with_error_sources;
        ms.errors = s.errors;
        ms.realisations = s.monte_carlo.realisations;
        const Eigen::Vector3d u0 = s.targets.front().direction_array();
        const MonteCarloRunner runner(geometry, r.reply, s.sound_speed_mps, u0, ms);
        MonteCarloSettings ms_best = ms;
        ms_best.front_end.cycles.decision_margin = 0.0;
        const MonteCarloRunner runner_best(geometry, r.reply, s.sound_speed_mps, u0, ms_best);
        for (const double snr_db : s.monte_carlo.snr_db) {
          c.monte_carlo.push_back(runner.run(snr_db));
          c.monte_carlo_best.push_back(runner_best.run(snr_db));
          c.analytic_at_mc_snr.push_back(analyzer.analyse(snr_db, s.targets.front()));
        }
        for (const auto& t : s.targets) {
          std::vector<PointAnalysis> analytic_row;
          for (const double snr_db : s.monte_carlo.snr_db) analytic_row.push_back(analyzer.analyse(snr_db, t));
          c.analytic_at_mc_snr_by_target.push_back(std::move(analytic_row));
          const Eigen::Vector3d u = t.direction_array();
          const auto j = unit_jacobian(u);
          const double range_m = t.slant_range_m();
          std::vector<MonteCarloAtTarget> row;
          for (const auto& m : c.monte_carlo) {
            MonteCarloAtTarget mt;
            if (m.correct > 0) {
              Eigen::Matrix2d cov;
              cov << m.sigma_cos_x * m.sigma_cos_x, m.cov_cos_xy, m.cov_cos_xy, m.sigma_cos_y * m.sigma_cos_y;
              const Eigen::Matrix3d p =
                  range_m * range_m * j * cov * j.transpose() + m.range_rms_m * m.range_rms_m * u * u.transpose();
              mt.horizontal_rms_m = std::sqrt(p(0, 0) + p(1, 1));
              mt.vertical_rms_m = std::sqrt(p(2, 2));
            } else {
              mt.horizontal_rms_m = mt.vertical_rms_m = std::numeric_limits<double>::quiet_NaN();
            }
            row.push_back(mt);
          }
          c.monte_carlo_at_target.push_back(std::move(row));
        }
      }
      result.candidates.push_back(std::move(c));
      if (progress) progress(result.candidates.size(), total);
    }
  }
  recommend(result, s.recommendation);
  // Check the recommendation against the real chain when the Monte Carlo ran at the design SNR.
  if (result.recommended) {
    const auto& c = result.candidates[*result.recommended];
    for (std::size_t k = 0; k < c.monte_carlo.size(); ++k) {
      if (std::abs(c.monte_carlo[k].snr_db - s.recommendation.design_snr_db) > 1e-9) continue;
      const auto& m = c.monte_carlo[k];
      const auto& b = c.monte_carlo_best[k];
      std::ostringstream check;
      check << "; Monte Carlo at " << short_number(m.snr_db) << " dB: " << b.wrong_cycle << " of " << b.trials
            << " best candidates wrong, " << (m.trials - m.correct) << " of " << m.trials
            << " fixes lost or wrong with the front end's margin";
      result.reason += check.str();
    }
  }
  return result;
}

void recommend(StudyResult& result, const RecommendationSpec& rule) {
  result.recommended.reset();
  std::optional<std::size_t> safest;
  for (std::size_t i = 0; i < result.candidates.size(); ++i) {
    auto& c = result.candidates[i];
    if (c.at_design_snr.empty())
      throw std::invalid_argument("candidate " + c.array_name + " has no design-SNR analysis");
    c.worst_wrong_cycle_at_design = 0.0;
    for (const auto& p : c.at_design_snr)
      c.worst_wrong_cycle_at_design = std::max(c.worst_wrong_cycle_at_design, p.cycle.wrong_best);
    c.monte_carlo_contradicts = false;
    for (const auto& b : c.monte_carlo_best) {
      if (std::abs(b.snr_db - rule.design_snr_db) > 1e-9) continue;
      // Poisson allowance on the count expected at the limit.
      const double expected = rule.max_wrong_cycle_probability * b.trials;
      c.monte_carlo_contradicts = b.wrong_cycle > expected + 3.0 * std::sqrt(expected) + 1.0;
    }
    const bool model_ok = c.worst_wrong_cycle_at_design <= rule.max_wrong_cycle_probability;
    // Only a disagreement is a contradiction: a candidate the model already rejects stays rejected.
    c.monte_carlo_contradicts = c.monte_carlo_contradicts && model_ok;
    c.eligible = model_ok && !c.monte_carlo_contradicts;
    if (!safest || c.worst_wrong_cycle_at_design < result.candidates[*safest].worst_wrong_cycle_at_design) safest = i;
    if (c.eligible && (!result.recommended ||
                       c.at_design_snr.front().bearing_std_budget_deg <
                           result.candidates[*result.recommended].at_design_snr.front().bearing_std_budget_deg)) {
      result.recommended = i;
    }
  }
  std::ostringstream why;
  if (result.recommended) {
    const auto& c = result.candidates[*result.recommended];
    std::size_t eligible = 0;
    for (const auto& k : result.candidates) eligible += k.eligible ? 1 : 0;
    why << c.array_name << " with " << c.reply_name << ": the smallest bearing error ("
        << short_number(c.at_design_snr.front().bearing_std_budget_deg) << " deg at the first target) of the "
        << eligible << " of " << result.candidates.size() << " candidates whose wrong-cycle probability at "
        << short_number(rule.design_snr_db) << " dB SNR is at most " << short_number(rule.max_wrong_cycle_probability)
        << " at every target (this one: " << short_number(c.worst_wrong_cycle_at_design) << ")";
    std::size_t overruled = 0;
    for (const auto& k : result.candidates) overruled += k.monte_carlo_contradicts ? 1 : 0;
    if (overruled > 0)
      why << "; " << overruled << " candidate(s) excluded because the Monte Carlo contradicts the model";
  } else if (safest) {
    const auto& c = result.candidates[*safest];
    why << "no candidate keeps the wrong-cycle probability at " << short_number(rule.design_snr_db)
        << " dB SNR at or below " << short_number(rule.max_wrong_cycle_probability) << "; the lowest is "
        << short_number(c.worst_wrong_cycle_at_design) << " (" << c.array_name << " with " << c.reply_name
        << "): raise the SNR, shorten the baseline or widen the band";
    std::size_t overruled = 0;
    for (const auto& k : result.candidates) overruled += k.monte_carlo_contradicts ? 1 : 0;
    if (overruled > 0) {
      why << " (" << overruled << " candidate(s) within the limit by the model are excluded because the Monte Carlo "
          << "at the design SNR found more wrong cycles)";
    }
  }
  result.reason = why.str();
}

}  // namespace usbl::design
