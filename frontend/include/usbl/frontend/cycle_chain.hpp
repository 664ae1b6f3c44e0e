#pragma once
/// \file
/// \brief Multi-ping cycle resolution without a known position: per transponder, the integer
/// candidates (cycle aliases) of consecutive replies are chained by direction, each chain of
/// aliases (a hypothesis) accumulates the envelope evidence of its pings, and a fix is
/// resolved when the summed evidence makes every other hypothesis improbable
/// (docs/front-end.md, "Prior-aided cycles and the tracker").

#include <usbl/array/cycle_resolution.hpp>

#include <Eigen/Core>

#include <cstddef>
#include <functional>
#include <optional>
#include <vector>

namespace usbl::frontend {

/// \brief Settings of CycleChains (processing.cycle_chain and max_wrong_cycle_probability).
struct CycleChainSettings {
  /// Association gate in direction cosine (distance between the candidates' u_fit).
  double gate = 0.1;
  /// Longer between two pings of a chain: the chain restarts.
  double max_gap_s = 2.0;
  /// A fix's evidence: at most this many pings of its chain, the nearest in time.
  std::size_t window_pings = 40;
  /// Cap on one ping's chi-square of a hypothesis above that ping's best.
  double max_ping_chi2 = 30.0;
  /// A fix is resolved when the posterior probability of the other hypotheses is below this.
  double max_wrong_cycle_probability = 1e-4;
  /// Degrees of freedom of one ping's chi-square at the right candidate (phases less the
  /// unknowns, plus the envelope's direction: n - 1 for a planar array of n elements, n for
  /// a 3-D one, whose |u| = 1 adds one).
  double dof_per_ping = 3.0;
  /// The fit test: a window whose best hypothesis sums a chi-square this improbable (or
  /// less) under its degrees of freedom resolves nothing (envelope or phases biased beyond
  /// their noise, e.g. by multipath, which no sum over pings averages down).
  double fit_probability = 1e-4;
};

/// \brief The decision for one ping added to CycleChains.
struct ChainDecision {
  /// Index (into the candidates given to add()) of the best hypothesis's candidate at this
  /// ping; empty when no hypothesis is admissible over the ping's window.
  std::optional<std::size_t> best;
  /// u_fit of that candidate (when best is set).
  Eigen::Vector3d best_u_fit = Eigen::Vector3d::Zero();
  /// Resolved: best is right with the posterior probability 1 - wrong_cycle_probability,
  /// below max_wrong_cycle_probability.
  bool resolved = false;
  double wrong_cycle_probability = 1.0;
  /// The best hypothesis's chi-square summed over the window (uncapped), and its limit.
  double fit_chi2 = 0.0;
  double fit_limit = 0.0;
  std::size_t chain = 0;         ///< the chain the ping belongs to (counted from 0)
  std::size_t window_pings = 0;  ///< pings whose evidence was summed
};

/// \brief Hypothesis chains of the cycle aliases of one transponder's replies, in time order.
/// The candidates of a ping continue those of the previous ping of its chain one to one,
/// each the only one within the gate of the other (aliases move together: the direction's
/// change between pings is far below the alias spacing). A ping restarts the chain after a
/// gap beyond max_gap_s, when two of its candidates are within twice the gate (the gate
/// cannot tell them apart), when an admissible candidate continues none of the previous ping
/// (the direction stepped beyond the gate) or an admissible one of the previous ping has no
/// continuation. A candidate listed outside the admissible region (see
/// array::CycleResolver::candidates) may start or end its hypothesis: it is impossible
/// there, and its hypothesis counts as impossible over every ping it is not admissible at.
/// The evidence of a hypothesis at a ping is its chi-square (phases and envelope) above the
/// ping's best admissible candidate, capped at max_ping_chi2; a fix's is the sum over a
/// window of window_pings pings of its chain around it (the whole chain when shorter), so
/// fixes before the evidence sufficed are resolved by the pings after them. A fix is
/// resolved only when the other hypotheses' posterior probability is below
/// max_wrong_cycle_probability and the best one's summed chi-square passes the fit test.
/// Decisions are never evidence.
class CycleChains {
 public:
  /// \brief Throws std::invalid_argument naming the setting that is out of range.
  explicit CycleChains(CycleChainSettings settings);

  /// \brief Adds the next ping (time not before the previous one's) with its candidates;
  /// candidates whose phases fit a plane wave much worse than the ping's best (a chi-square
  /// 40 above it: a weight of 2e-9) are left out. Throws std::invalid_argument for a time
  /// out of order or not finite.
  void add(double t_s, const std::vector<array::CycleCandidate>& candidates);

  /// \brief One decision per add(), in order.
  [[nodiscard]] std::vector<ChainDecision> decide() const;

 private:
  // What the association and the decision read of a candidate; the integer cycles are not
  // kept (a decision names its candidate by index and gives its direction), so a block's
  // store holds no allocation per candidate.
  struct Kept {
    Eigen::Vector3d u_fit = Eigen::Vector3d::Zero();
    double phase_chi2 = 0.0;
    double direction_chi2 = 0.0;
    bool admissible = false;
  };
  struct Ping {
    double t_s = 0.0;
    std::vector<Kept> candidates;         // kept ones
    std::vector<std::size_t> index;       // into the ping's candidates as given
    std::vector<std::size_t> hypothesis;  // per kept candidate, within its chain
    std::optional<std::size_t> chain;     // empty: no candidate
  };
  [[nodiscard]] bool spaced(const Ping& p) const;
  [[nodiscard]] bool associate(const Ping& previous, Ping& next, std::size_t& hypotheses) const;
  void decide_chain(std::size_t chain, const std::vector<std::size_t>& members, std::vector<ChainDecision>& out) const;

  CycleChainSettings settings_;
  std::vector<Ping> pings_;
  std::vector<std::size_t> hypotheses_per_chain_;
  std::optional<std::size_t> last_member_;
};

/// \brief Pings of one transponder whose alias chains are decided together (plus a window's
/// reach either side): the aliases held at once stay a few MB for the 0.3 m cross at
/// 12-22 kHz, for 31 % more listing than one block per recording.
inline constexpr std::size_t kChainBlockPings = 256;
/// \brief Fewest pings of a chain whose evidence may decide a fix: unrelated directions line
/// up with a wrong alias by chance (the alias lattice repeats), but rarely this many times in
/// a row.
inline constexpr std::size_t kChainMinPings = 10;

/// \brief True when consecutive pings' envelope directions (cosines and their 2 x 2
/// covariances) differ by more than their noise plus the association gate allow: the
/// chi-square of the difference, against the summed covariances and gate^2 per axis, is
/// beyond `gate_chi2` (2 degrees of freedom). The envelope needs no cycle, so such pings are
/// not one track and no chain may join them.
[[nodiscard]] bool envelope_directions_jump(const Eigen::Vector2d& previous_cosines,
                                            const Eigen::Matrix2d& previous_covariance,
                                            const Eigen::Vector2d& next_cosines, const Eigen::Matrix2d& next_covariance,
                                            double gate, double gate_chi2);

/// \brief A ping's decision from decide_chain_run: empty when its chain's window summed
/// fewer than the run's min_pings pings.
struct ChainRunDecision {
  std::optional<ChainDecision> chain;
};

/// \brief The chain decisions of one run of pings (times t_s, in order; `candidates_of(j)`
/// lists ping j's candidates, called once per ping and block), decided in blocks of
/// `block_pings` pings each with window_pings pings either side. A ping's decision depends
/// only on the pings within that reach of it in its chain, so the blocks make the decisions
/// of one CycleChains over the whole run (best, resolved, window; the probabilities to the
/// rounding of sums taken from another start), while only one block's candidates are held. A decision
/// whose window summed fewer than `min_pings` pings is left empty. Throws
/// std::invalid_argument for block_pings 0 (and as CycleChains does).
[[nodiscard]] std::vector<ChainRunDecision> decide_chain_run(
    const CycleChainSettings& settings, const std::vector<double>& t_s,
    const std::function<std::vector<array::CycleCandidate>(std::size_t)>& candidates_of,
    std::size_t block_pings = kChainBlockPings, std::size_t min_pings = kChainMinPings);

/// \brief One ping of a transponder for decide_chain_runs: its time and envelope direction
/// (cosines and their 2 x 2 covariance).
struct ChainPing {
  double t_s = 0.0;
  Eigen::Vector2d coarse_cosines = Eigen::Vector2d::Zero();
  Eigen::Matrix2d coarse_covariance = Eigen::Matrix2d::Zero();
};

/// \brief decide_chain_run over each run of consecutive pings between envelope jumps
/// (envelope_directions_jump with the settings' gate and `gate_chi2`): no chain joins pings
/// whose envelopes say they are not one track, however well their aliases line up.
/// `candidates_of(j)` lists pings[j]'s candidates.
[[nodiscard]] std::vector<ChainRunDecision> decide_chain_runs(
    const CycleChainSettings& settings, const std::vector<ChainPing>& pings,
    const std::function<std::vector<array::CycleCandidate>(std::size_t)>& candidates_of, double gate_chi2,
    std::size_t block_pings = kChainBlockPings, std::size_t min_pings = kChainMinPings);

}  // namespace usbl::frontend
