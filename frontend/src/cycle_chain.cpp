#include <usbl/frontend/cycle_chain.hpp>

#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace usbl::frontend {
namespace {

// Candidates whose phases fit a plane wave this much worse than the ping's best weigh
// exp(-20) = 2e-9 of it: they cannot matter against max_wrong_cycle_probability, and the
// aliases of one ping (lattice translates) all share the best's phase misfit.
constexpr double kPhaseChi2AboveBest = 40.0;

constexpr double kImpossible = std::numeric_limits<double>::infinity();

// The x where P(chi-square with `dof` degrees of freedom > x) = p, by Wilson and Hilferty's
// cube-root normal approximation (within 1 % of x from 3 degrees of freedom on at 1e-4),
// the normal quantile by bisection on erfc.
double chi2_quantile(double dof, double p) {
  double lo = 0.0, hi = 40.0;
  for (int i = 0; i < 100; ++i) {
    const double z = 0.5 * (lo + hi);
    (0.5 * std::erfc(z / std::sqrt(2.0)) > p ? lo : hi) = z;
  }
  const double z = 0.5 * (lo + hi);
  const double a = 2.0 / (9.0 * dof);
  const double c = 1.0 - a + z * std::sqrt(a);
  return dof * c * c * c;
}

}  // namespace

CycleChains::CycleChains(CycleChainSettings settings) : settings_(settings) {
  auto fail = [](const std::string& what, double v) {
    throw std::invalid_argument("cycle chain " + what + ", got " + std::to_string(v));
  };
  if (!(settings.gate > 0.0 && settings.gate < 0.5)) fail("gate must be in (0, 0.5)", settings.gate);
  if (!(settings.max_gap_s > 0.0) || !std::isfinite(settings.max_gap_s)) {
    fail("max_gap_s must be positive", settings.max_gap_s);
  }
  if (settings.window_pings == 0) fail("window_pings must be at least 1", 0.0);
  if (!(settings.max_ping_chi2 > 0.0)) fail("max_ping_chi2 must be positive", settings.max_ping_chi2);
  if (!(settings.max_wrong_cycle_probability > 0.0 && settings.max_wrong_cycle_probability < 1.0)) {
    fail("max_wrong_cycle_probability must be in (0, 1)", settings.max_wrong_cycle_probability);
  }
  if (!(settings.dof_per_ping >= 1.0) || !std::isfinite(settings.dof_per_ping)) {
    fail("dof_per_ping must be at least 1", settings.dof_per_ping);
  }
  if (!(settings.fit_probability > 0.0 && settings.fit_probability < 1.0)) {
    fail("fit_probability must be in (0, 1)", settings.fit_probability);
  }
}

bool CycleChains::spaced(const Ping& p) const {
  for (std::size_t a = 0; a < p.candidates.size(); ++a) {
    for (std::size_t b = a + 1; b < p.candidates.size(); ++b) {
      if ((p.candidates[a].u_fit - p.candidates[b].u_fit).norm() <= 2.0 * settings_.gate) return false;
    }
  }
  return true;
}

bool CycleChains::associate(const Ping& previous, Ping& next, std::size_t& hypotheses) const {
  const std::size_t n_prev = previous.candidates.size();
  std::vector<int> successors(n_prev, 0);
  std::vector<std::optional<std::size_t>> from(next.candidates.size());
  bool any = false;
  for (std::size_t c = 0; c < next.candidates.size(); ++c) {
    int found = 0;
    for (std::size_t p = 0; p < n_prev; ++p) {
      if ((next.candidates[c].u_fit - previous.candidates[p].u_fit).norm() <= settings_.gate) {
        ++found;
        ++successors[p];
        from[c] = p;
      }
    }
    if (found > 1) return false;
    if (found == 0 && next.candidates[c].admissible) return false;  // stepped beyond the gate
    any = any || found == 1;
  }
  for (std::size_t p = 0; p < n_prev; ++p) {
    if (successors[p] > 1) return false;
    if (successors[p] == 0 && previous.candidates[p].admissible) return false;
  }
  if (!any) return false;
  next.hypothesis.assign(next.candidates.size(), 0);
  for (std::size_t c = 0; c < next.candidates.size(); ++c) {
    // An alias entering the listed region outside the admissible one starts its hypothesis.
    next.hypothesis[c] = from[c] ? previous.hypothesis[*from[c]] : hypotheses++;
  }
  return true;
}

void CycleChains::add(double t_s, const std::vector<array::CycleCandidate>& candidates) {
  if (!std::isfinite(t_s) || (!pings_.empty() && t_s < pings_.back().t_s)) {
    throw std::invalid_argument("cycle chain pings must come in time order, got " + std::to_string(t_s) + " s");
  }
  Ping p;
  p.t_s = t_s;
  double best_phase = kImpossible;
  for (const auto& c : candidates) best_phase = std::min(best_phase, c.phase_chi2);
  for (std::size_t i = 0; i < candidates.size(); ++i) {
    if (!(candidates[i].phase_chi2 <= best_phase + kPhaseChi2AboveBest)) continue;
    const auto& c = candidates[i];
    p.candidates.push_back(Kept{c.u_fit, c.phase_chi2, c.direction_chi2, c.admissible});
    p.index.push_back(i);
  }
  if (p.candidates.empty()) {
    pings_.push_back(std::move(p));
    return;
  }
  const bool can_chain = spaced(p);
  std::size_t* hypotheses = nullptr;
  if (can_chain && last_member_) {
    const Ping& previous = pings_[*last_member_];
    std::size_t& count = hypotheses_per_chain_[*previous.chain];
    if (t_s - previous.t_s <= settings_.max_gap_s && associate(previous, p, count)) {
      p.chain = previous.chain;
      hypotheses = &count;
    }
  }
  if (hypotheses == nullptr) {
    // A new chain: every candidate its own hypothesis.
    p.chain = hypotheses_per_chain_.size();
    hypotheses_per_chain_.push_back(p.candidates.size());
    p.hypothesis.resize(p.candidates.size());
    for (std::size_t c = 0; c < p.candidates.size(); ++c) p.hypothesis[c] = c;
  }
  // A ping whose candidates cannot be told apart by the gate ends its chain here.
  last_member_ = can_chain ? std::optional<std::size_t>(pings_.size()) : std::nullopt;
  pings_.push_back(std::move(p));
}

void CycleChains::decide_chain(std::size_t chain, const std::vector<std::size_t>& members,
                               std::vector<ChainDecision>& out) const {
  const std::size_t hypotheses = hypotheses_per_chain_[chain];
  const std::size_t m = members.size();
  // Per member ping and hypothesis: the capped chi-square above the ping's best admissible
  // candidate, or impossible (not listed, or not admissible). A ping with no admissible
  // candidate fits no direction at all and carries no evidence (every hypothesis 0).
  std::vector<double> cost(m * hypotheses, kImpossible);
  std::vector<double> raw(m * hypotheses, 0.0);  // uncapped, for the fit test
  std::vector<bool> usable(m, false);
  for (std::size_t j = 0; j < m; ++j) {
    const Ping& p = pings_[members[j]];
    double best = kImpossible;
    for (const auto& c : p.candidates) {
      if (c.admissible) best = std::min(best, c.phase_chi2 + c.direction_chi2);
    }
    usable[j] = std::isfinite(best);
    if (!usable[j]) {
      std::fill(cost.begin() + static_cast<std::ptrdiff_t>(j * hypotheses),
                cost.begin() + static_cast<std::ptrdiff_t>((j + 1) * hypotheses), 0.0);
      continue;
    }
    for (std::size_t c = 0; c < p.candidates.size(); ++c) {
      const auto& cand = p.candidates[c];
      if (!cand.admissible) continue;
      cost[j * hypotheses + p.hypothesis[c]] =
          std::min(cand.phase_chi2 + cand.direction_chi2 - best, settings_.max_ping_chi2);
      raw[j * hypotheses + p.hypothesis[c]] = cand.phase_chi2 + cand.direction_chi2;
    }
  }
  // Prefix sums of the finite costs and counts of the impossible ones, per hypothesis.
  std::vector<double> sum((m + 1) * hypotheses, 0.0), raw_sum((m + 1) * hypotheses, 0.0);
  std::vector<std::size_t> impossible((m + 1) * hypotheses, 0), evidence((m + 1), 0);
  for (std::size_t j = 0; j < m; ++j) {
    for (std::size_t h = 0; h < hypotheses; ++h) {
      const double c = cost[j * hypotheses + h];
      sum[(j + 1) * hypotheses + h] = sum[j * hypotheses + h] + (std::isfinite(c) ? c : 0.0);
      impossible[(j + 1) * hypotheses + h] = impossible[j * hypotheses + h] + (std::isfinite(c) ? 0 : 1);
      raw_sum[(j + 1) * hypotheses + h] = raw_sum[j * hypotheses + h] + raw[j * hypotheses + h];
    }
    evidence[j + 1] = evidence[j] + (usable[j] ? 1 : 0);
  }
  const std::size_t w = std::min(settings_.window_pings, m);
  for (std::size_t j = 0; j < m; ++j) {
    ChainDecision& d = out[members[j]];
    d.chain = chain;
    if (!usable[j]) continue;
    const std::size_t start = std::min(j >= w / 2 ? j - w / 2 : 0, m - w);
    const std::size_t end = start + w;
    d.window_pings = w;
    double best = kImpossible;
    std::size_t best_h = 0;
    for (std::size_t h = 0; h < hypotheses; ++h) {
      if (impossible[end * hypotheses + h] != impossible[start * hypotheses + h]) continue;
      const double s = sum[end * hypotheses + h] - sum[start * hypotheses + h];
      if (s < best) {
        best = s;
        best_h = h;
      }
    }
    if (!std::isfinite(best)) continue;
    double others = 0.0;
    for (std::size_t h = 0; h < hypotheses; ++h) {
      if (h == best_h || impossible[end * hypotheses + h] != impossible[start * hypotheses + h]) continue;
      others += std::exp(-0.5 * (sum[end * hypotheses + h] - sum[start * hypotheses + h] - best));
    }
    d.wrong_cycle_probability = others / (1.0 + others);
    d.fit_chi2 = raw_sum[end * hypotheses + best_h] - raw_sum[start * hypotheses + best_h];
    d.fit_limit = chi2_quantile(settings_.dof_per_ping * static_cast<double>(evidence[end] - evidence[start]),
                                settings_.fit_probability);
    d.resolved = d.wrong_cycle_probability < settings_.max_wrong_cycle_probability && d.fit_chi2 <= d.fit_limit;
    const Ping& p = pings_[members[j]];
    for (std::size_t c = 0; c < p.candidates.size(); ++c) {
      if (p.hypothesis[c] == best_h) {
        d.best = p.index[c];
        d.best_u_fit = p.candidates[c].u_fit;
      }
    }
    if (!d.best) d.resolved = false;
  }
}

std::vector<ChainDecision> CycleChains::decide() const {
  std::vector<ChainDecision> out(pings_.size());
  std::vector<std::vector<std::size_t>> members(hypotheses_per_chain_.size());
  for (std::size_t i = 0; i < pings_.size(); ++i) {
    if (pings_[i].chain) members[*pings_[i].chain].push_back(i);
  }
  for (std::size_t chain = 0; chain < members.size(); ++chain) decide_chain(chain, members[chain], out);
  return out;
}

bool envelope_directions_jump(const Eigen::Vector2d& previous_cosines, const Eigen::Matrix2d& previous_covariance,
                              const Eigen::Vector2d& next_cosines, const Eigen::Matrix2d& next_covariance, double gate,
                              double gate_chi2) {
  const Eigen::Vector2d d = next_cosines - previous_cosines;
  const Eigen::Matrix2d S = previous_covariance + next_covariance + gate * gate * Eigen::Matrix2d::Identity();
  return d.dot(S.inverse() * d) > gate_chi2;
}

std::vector<ChainRunDecision> decide_chain_run(
    const CycleChainSettings& settings, const std::vector<double>& t_s,
    const std::function<std::vector<array::CycleCandidate>(std::size_t)>& candidates_of, std::size_t block_pings,
    std::size_t min_pings) {
  if (block_pings == 0) throw std::invalid_argument("cycle chain block_pings must be at least 1, got 0");
  const std::size_t n = t_s.size();
  std::vector<ChainRunDecision> out(n);
  const std::size_t reach = settings.window_pings;
  for (std::size_t begin = 0; begin < n; begin += block_pings) {
    const std::size_t lo = begin >= reach ? begin - reach : 0;
    const std::size_t end = std::min(n, begin + block_pings);
    const std::size_t hi = std::min(n, end + reach);
    CycleChains block(settings);
    for (std::size_t j = lo; j < hi; ++j) block.add(t_s[j], candidates_of(j));
    const auto decisions = block.decide();
    for (std::size_t j = begin; j < end; ++j) {
      if (decisions[j - lo].window_pings < min_pings) continue;
      out[j].chain = decisions[j - lo];
    }
  }
  return out;
}

std::vector<ChainRunDecision> decide_chain_runs(
    const CycleChainSettings& settings, const std::vector<ChainPing>& pings,
    const std::function<std::vector<array::CycleCandidate>(std::size_t)>& candidates_of, double gate_chi2,
    std::size_t block_pings, std::size_t min_pings) {
  std::vector<ChainRunDecision> out;
  out.reserve(pings.size());
  std::size_t start = 0;
  auto decide_run = [&](std::size_t end) {
    std::vector<double> t_s;
    t_s.reserve(end - start);
    for (std::size_t j = start; j < end; ++j) t_s.push_back(pings[j].t_s);
    auto run = decide_chain_run(
        settings, t_s, [&](std::size_t j) { return candidates_of(start + j); }, block_pings, min_pings);
    out.insert(out.end(), run.begin(), run.end());
    start = end;
  };
  for (std::size_t j = 1; j < pings.size(); ++j) {
    const ChainPing& p = pings[j - 1];
    const ChainPing& q = pings[j];
    if (envelope_directions_jump(p.coarse_cosines, p.coarse_covariance, q.coarse_cosines, q.coarse_covariance,
                                 settings.gate, gate_chi2)) {
      decide_run(j);
    }
  }
  if (start < pings.size()) decide_run(pings.size());
  return out;
}

}  // namespace usbl::frontend
