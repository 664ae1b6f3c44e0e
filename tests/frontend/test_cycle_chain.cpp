#include <usbl/core/errors.hpp>
#include <usbl/frontend/cycle_chain.hpp>
#include <usbl/io/config.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

using usbl::array::CycleCandidate;
using namespace usbl::frontend;

namespace {

// A planar array's aliases: lattice translates of the fine direction, here the cross's
// checkerboard of side 0.25 (nearest aliases 0.354 apart diagonally, as the 0.3 m cross at
// 19.5 kHz). The envelope's direction has sigma 0.18 per axis (about 14 dB after the matched
// filter), so one ping's nearest alias is only (0.354 / 0.18)^2 = 3.9 of chi-square worse
// on average: far from the 18.4 that P_wrong < 1e-4 needs.
constexpr double kSide = 0.25;
constexpr double kCoarseSigma = 0.18;
constexpr double kFineSigma = 0.005;
constexpr double kTolerance = 1.02;  // the solve's unit-circle tolerance
constexpr double kMargin = 0.2;      // listed beyond it (twice the default gate)

struct Ping {
  std::vector<CycleCandidate> candidates;
  std::size_t truth = 0;  // index of the right alias
};

// The candidates of one ping whose true direction cosines are `u`, with the envelope's
// direction at `coarse` and the phases' at `fine`.
Ping ping_at(const Eigen::Vector2d& fine, const Eigen::Vector2d& coarse) {
  Ping p;
  for (int a = -8; a <= 8; ++a) {
    for (int b = -8; b <= 8; ++b) {
      if ((a + b) % 2 != 0) continue;
      const Eigen::Vector2d u = fine + kSide * Eigen::Vector2d(a, b);
      if (u.norm() > kTolerance + kMargin) continue;
      CycleCandidate c;
      c.cycles = {a, b, 0};
      c.u_fit.head<2>() = u;
      c.phase_chi2 = 1.3;  // the same for every alias
      c.direction_chi2 = (u - coarse).squaredNorm() / (kCoarseSigma * kCoarseSigma);
      c.admissible = u.norm() <= kTolerance;
      if (a == 0 && b == 0) p.truth = p.candidates.size();
      p.candidates.push_back(c);
    }
  }
  return p;
}

// A direction rolling 2 deg at 8 s (0.035 in cosine) about (0.3, -0.2), pings every 0.2 s.
Eigen::Vector2d truth_at(double t_s) {
  return Eigen::Vector2d(0.3 + 0.035 * std::sin(2.0 * M_PI * t_s / 8.0), -0.2 + 0.01 * t_s);
}

Ping noisy_ping(double t_s, std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  const Eigen::Vector2d u = truth_at(t_s);
  const Eigen::Vector2d fine = u + kFineSigma * Eigen::Vector2d(n(rng), n(rng));
  const Eigen::Vector2d coarse = u + kCoarseSigma * Eigen::Vector2d(n(rng), n(rng));
  return ping_at(fine, coarse);
}

}  // namespace

TEST(CycleChains, BadConfigurationIsRejected) {
  auto rejects = [](CycleChainSettings s, const std::string& what) {
    try {
      CycleChains chains(s);
      ADD_FAILURE() << what << " was accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
  };
  CycleChainSettings s;
  s.gate = 0.0;
  rejects(s, "gate");
  s.gate = 0.5;
  rejects(s, "gate");
  s = {};
  s.max_gap_s = -1.0;
  rejects(s, "max_gap_s");
  s = {};
  s.window_pings = 0;
  rejects(s, "window_pings");
  s = {};
  s.max_ping_chi2 = 0.0;
  rejects(s, "max_ping_chi2");
  s = {};
  s.max_wrong_cycle_probability = 1.0;
  rejects(s, "max_wrong_cycle_probability");

  const std::string base =
      "sound_speed_mps: 1500.0\n"
      "array: {elements_m: [[0.15, 0, 0], [0, 0.15, 0], [-0.15, 0, 0], [0, -0.15, 0]]}\n"
      "installation: {heading_deg: 0, pitch_deg: 0, roll_deg: 0, lever_arm_m: [0, 0, 0]}\n"
      "transponders:\n"
      "  - id: T1\n"
      "    reply: {type: lfm, f_start_hz: 20000, f_end_hz: 24000, duration_s: 0.004}\n"
      "    turnaround_s: 0.010\n"
      "pings: {first_s: 0.05, interval_s: 0.25}\n";
  auto config_rejects = [&](const std::string& chain, const std::string& key) {
    try {
      (void)usbl::io::parse_system_config(base + "processing: {cycle_chain: " + chain + "}\n", "chain.yaml");
      ADD_FAILURE() << chain << " was accepted";
    } catch (const usbl::core::InputError& e) {
      EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << e.what();
    }
  };
  config_rejects("{gate: 0.6}", "processing.cycle_chain.gate");
  config_rejects("{gate: 0}", "processing.cycle_chain.gate");
  config_rejects("{max_gap_s: -2}", "processing.cycle_chain.max_gap_s");
  config_rejects("{window_pings: 2.5}", "processing.cycle_chain.window_pings");
  config_rejects("{window_pings: 0}", "processing.cycle_chain.window_pings");
  config_rejects("{max_ping_chi2: 0}", "processing.cycle_chain.max_ping_chi2");
  config_rejects("{gates: 0.1}", "gates");
  const auto ok = usbl::io::parse_system_config(
      base + "processing: {cycle_chain: {gate: 0.08, max_gap_s: 1.5, window_pings: 20, max_ping_chi2: 25}}\n",
      "ok.yaml");
  EXPECT_EQ(ok.processing.cycle_chain.gate, 0.08);
  EXPECT_EQ(ok.processing.cycle_chain.window_pings, 20.0);
  const auto again = usbl::io::parse_system_config(usbl::io::system_config_to_yaml(ok), "again.yaml");
  EXPECT_EQ(again.processing.cycle_chain.max_gap_s, 1.5);
  EXPECT_EQ(again.processing.cycle_chain.max_ping_chi2, 25.0);

  CycleChains chains{CycleChainSettings{}};
  chains.add(1.0, {});
  EXPECT_THROW(chains.add(0.5, {}), std::invalid_argument) << "pings out of time order";
}

TEST(CycleChains, RightAliasWinsOverPingsWhereOnePingIsAmbiguous) {
  std::mt19937 rng(17);
  CycleChains chains{CycleChainSettings{}};
  std::vector<Ping> pings;
  int single_resolved = 0;
  for (int i = 0; i < 30; ++i) {
    pings.push_back(noisy_ping(0.2 * i, rng));
    chains.add(0.2 * i, pings.back().candidates);
    CycleChains alone{CycleChainSettings{}};
    alone.add(0.0, pings.back().candidates);
    if (alone.decide()[0].resolved) ++single_resolved;
  }
  // One ping's nearest aliases (four at 3.9 of chi-square on average) leave P_wrong near 1.
  EXPECT_EQ(single_resolved, 0) << "a single ping at this envelope noise should not resolve";
  const auto decisions = chains.decide();
  ASSERT_EQ(decisions.size(), pings.size());
  for (std::size_t i = 0; i < pings.size(); ++i) {
    // 30 pings sum about 30 x 3.9 = 117 of chi-square against the nearest alias: P_wrong
    // ~ 4 exp(-58), resolved everywhere, and on the right alias.
    EXPECT_EQ(decisions[i].chain, 0u) << "ping " << i << ": the direction moves 0.006 per ping, far inside the gate";
    EXPECT_TRUE(decisions[i].resolved) << "ping " << i << " P_wrong " << decisions[i].wrong_cycle_probability;
    ASSERT_TRUE(decisions[i].best);
    EXPECT_EQ(*decisions[i].best, pings[i].truth) << "ping " << i;
    EXPECT_EQ(decisions[i].window_pings, 30u);
  }
}

TEST(CycleChains, ChainRestartsAtAGapAndAtAStepBeyondTheGate) {
  std::mt19937 rng(5);
  CycleChains chains{CycleChainSettings{}};
  // 10 pings, a 3 s gap (beyond max_gap_s = 2 s), 10 pings, then the direction steps by 0.15
  // (beyond the 0.1 gate, under half the 0.354 spacing: a cycle slip or a jump) for 10 more.
  std::vector<double> times;
  for (int i = 0; i < 10; ++i) times.push_back(0.2 * i);
  for (int i = 0; i < 20; ++i) times.push_back(4.8 + 0.2 * i);
  for (std::size_t i = 0; i < times.size(); ++i) {
    Ping p = noisy_ping(times[i], rng);
    if (i >= 20) {
      for (auto& c : p.candidates) c.u_fit.x() += 0.15;
    }
    chains.add(times[i], p.candidates);
  }
  const auto d = chains.decide();
  for (std::size_t i = 0; i < d.size(); ++i) {
    const std::size_t expected = i < 10 ? 0 : (i < 20 ? 1 : 2);
    EXPECT_EQ(d[i].chain, expected) << "ping " << i << " at " << times[i] << " s";
    EXPECT_EQ(d[i].window_pings, 10u) << "ping " << i << ": each chain holds only its own 10 pings";
  }
}

TEST(CycleChains, WrongAliasIsNotAccepted) {
  // Envelope evidence exactly halfway between the right alias and its neighbour, every ping:
  // the two tie however many pings are summed, so neither may be accepted.
  {
    CycleChains chains{CycleChainSettings{}};
    for (int i = 0; i < 60; ++i) {
      const Eigen::Vector2d u = truth_at(0.2 * i);
      chains.add(0.2 * i, ping_at(u, u + Eigen::Vector2d(0.125, 0.125)).candidates);
    }
    for (const auto& d : chains.decide()) {
      EXPECT_FALSE(d.resolved) << "a tie between two aliases was resolved, P_wrong " << d.wrong_cycle_probability;
      EXPECT_GT(d.wrong_cycle_probability, 0.4) << "two equal hypotheses should share the probability";
    }
  }
  // A persistent envelope bias of 0.7 of the diagonal alias step at high SNR (envelope sigma
  // 0.04, as multipath at 27 dB): the neighbour alias fits the envelope best on every ping
  // and wins the posterior, but the window's summed chi-square (about 40 pings x
  // (0.3 x 0.354 / 0.04)^2 = 7 above their 3 degrees of freedom each) fails the fit test.
  {
    CycleChains chains{CycleChainSettings{}};
    for (int i = 0; i < 40; ++i) {
      const Eigen::Vector2d u = truth_at(0.2 * i);
      Ping p = ping_at(u, u + 0.7 * Eigen::Vector2d(0.25, 0.25));
      for (auto& c : p.candidates) c.direction_chi2 *= (kCoarseSigma * kCoarseSigma) / (0.04 * 0.04);
      chains.add(0.2 * i, p.candidates);
    }
    for (const auto& d : chains.decide()) {
      EXPECT_FALSE(d.resolved) << "a biased envelope resolved: fit " << d.fit_chi2 << " limit " << d.fit_limit;
      EXPECT_LT(d.wrong_cycle_probability, 1e-4) << "the bias should make the neighbour win the posterior";
      EXPECT_GT(d.fit_chi2, d.fit_limit);
    }
  }
  // Monte Carlo of short chains at low evidence (20-ping chains, envelope sigma 0.25 per
  // axis: (0.354 / 0.25)^2 = 2 of chi-square per ping against the nearest alias, 40 per
  // chain, twice what P_wrong < 1e-4 needs): a wrong accepted alias is a 1e-4 event per
  // accepted fix at worst, so none in these few thousand.
  std::mt19937 rng(99);
  std::normal_distribution<double> n(0.0, 1.0);
  int accepted = 0, wrong = 0;
  for (int chain = 0; chain < 300; ++chain) {
    CycleChains chains{CycleChainSettings{}};
    std::vector<Ping> pings;
    for (int i = 0; i < 20; ++i) {
      const Eigen::Vector2d u = truth_at(0.2 * i);
      Ping p = ping_at(u, u + 0.25 * Eigen::Vector2d(n(rng), n(rng)));
      for (auto& c : p.candidates) {
        c.direction_chi2 *= (kCoarseSigma * kCoarseSigma) / (0.25 * 0.25);
      }
      chains.add(0.2 * i, p.candidates);
      pings.push_back(p);
    }
    const auto d = chains.decide();
    for (std::size_t i = 0; i < d.size(); ++i) {
      if (!d[i].resolved) continue;
      ++accepted;
      if (*d[i].best != pings[i].truth) ++wrong;
    }
  }
  EXPECT_EQ(wrong, 0) << "of " << accepted << " accepted fixes";
  EXPECT_GT(accepted, 0) << "some 20-ping chains carry enough evidence";
}

namespace {

// `count` noise-free pings 0.2 s apart from `t0_s`: the envelope's direction on the truth,
// sigma `coarse_sigma` per axis.
std::vector<Ping> clean_run(int count, double t0_s, double coarse_sigma) {
  std::vector<Ping> pings;
  for (int i = 0; i < count; ++i) {
    const Eigen::Vector2d u = truth_at(t0_s + 0.2 * i);
    Ping p = ping_at(u, u);
    for (auto& c : p.candidates) c.direction_chi2 *= (kCoarseSigma * kCoarseSigma) / (coarse_sigma * coarse_sigma);
    pings.push_back(p);
  }
  return pings;
}

std::vector<ChainPing> chain_pings(const std::vector<Ping>& pings, const std::vector<Eigen::Vector2d>& envelope,
                                   double coarse_sigma) {
  std::vector<ChainPing> out;
  for (std::size_t i = 0; i < pings.size(); ++i) {
    out.push_back(ChainPing{0.2 * static_cast<double>(i), envelope[i],
                            coarse_sigma * coarse_sigma * Eigen::Matrix2d::Identity()});
  }
  return out;
}

// The tracker's default gate probability 1e-3 as a 2-dof chi-square: -2 ln(1e-3).
const double kGateChi2 = -2.0 * std::log(1e-3);

}  // namespace

TEST(ChainRuns, BadBlockSizeIsRejected) {
  const std::vector<double> t_s{0.0, 0.2};
  EXPECT_THROW((void)decide_chain_run(
                   CycleChainSettings{}, t_s, [](std::size_t) { return std::vector<CycleCandidate>{}; }, 0),
               std::invalid_argument)
      << "block_pings 0 would never advance";
}

TEST(ChainRuns, AChainDecidesOnlyFromTenPings) {
  // Noise-free envelopes at sigma 0.18: each ping's four nearest aliases are 3.9 of
  // chi-square worse, so 9 pings sum 35 against each (P_wrong ~ 4 exp(-17) = 1e-7) and the
  // chains alone resolve them; the run's guard still leaves a chain shorter than
  // kChainMinPings undecided (unrelated directions line up that well by chance).
  for (const int count : {static_cast<int>(kChainMinPings) - 1, static_cast<int>(kChainMinPings)}) {
    const auto pings = clean_run(count, 0.0, kCoarseSigma);
    CycleChains alone{CycleChainSettings{}};
    std::vector<double> t_s;
    for (int i = 0; i < count; ++i) {
      alone.add(0.2 * i, pings[static_cast<std::size_t>(i)].candidates);
      t_s.push_back(0.2 * i);
    }
    for (const auto& d : alone.decide()) {
      ASSERT_TRUE(d.resolved) << count << " clean pings should resolve without the guard, P_wrong "
                              << d.wrong_cycle_probability;
    }
    const auto run = decide_chain_run(CycleChainSettings{}, t_s, [&](std::size_t j) { return pings[j].candidates; });
    ASSERT_EQ(run.size(), pings.size());
    for (std::size_t i = 0; i < run.size(); ++i) {
      if (count < static_cast<int>(kChainMinPings)) {
        EXPECT_FALSE(run[i].chain) << "ping " << i << " of a " << count << "-ping chain was decided";
      } else {
        ASSERT_TRUE(run[i].chain) << "ping " << i << " of a " << count << "-ping chain was not decided";
        EXPECT_TRUE(run[i].chain->resolved);
        ASSERT_TRUE(run[i].chain->best);
        EXPECT_EQ(*run[i].chain->best, pings[i].truth) << "ping " << i;
        EXPECT_EQ(run[i].chain->best_u_fit, pings[i].candidates[pings[i].truth].u_fit) << "ping " << i;
      }
    }
  }
}

TEST(ChainRuns, AnEnvelopeJumpCutsTheChain) {
  // 30 pings whose aliases move smoothly (the chains alone join them all), but whose
  // envelope jumps by 0.5 in cos_x after 15 pings. At an envelope sigma of 0.05 per axis the
  // jump's chi-square is 0.5^2 / (2 x 0.05^2 + 0.1^2 gate) = 16.7, beyond the 13.8 of a
  // 1e-3 gate: not one track, so each side is its own run of 15 pings.
  constexpr double sigma = 0.05;
  const auto pings = clean_run(30, 0.0, sigma);
  std::vector<Eigen::Vector2d> envelope;
  for (int i = 0; i < 30; ++i) envelope.push_back(truth_at(0.2 * i) + Eigen::Vector2d(i < 15 ? 0.0 : 0.5, 0.0));
  CycleChains alone{CycleChainSettings{}};
  for (int i = 0; i < 30; ++i) alone.add(0.2 * i, pings[static_cast<std::size_t>(i)].candidates);
  for (const auto& d : alone.decide()) ASSERT_EQ(d.window_pings, 30u) << "the aliases alone should form one chain";
  EXPECT_FALSE(envelope_directions_jump(envelope[13], sigma * sigma * Eigen::Matrix2d::Identity(), envelope[14],
                                        sigma * sigma * Eigen::Matrix2d::Identity(), 0.1, kGateChi2))
      << "a 0.006 step of the envelope is no jump";
  const auto run = decide_chain_runs(
      CycleChainSettings{}, chain_pings(pings, envelope, sigma), [&](std::size_t j) { return pings[j].candidates; },
      kGateChi2);
  ASSERT_EQ(run.size(), pings.size());
  for (std::size_t i = 0; i < run.size(); ++i) {
    ASSERT_TRUE(run[i].chain) << "ping " << i;
    EXPECT_EQ(run[i].chain->window_pings, 15u) << "ping " << i << ": a chain joined pings across the envelope's jump";
  }
}

TEST(ChainRuns, BlocksDecideAsOnePass) {
  // 120 noisy pings decided in blocks of 7 (each with the 40-ping window's reach either
  // side) and in one block: every decision the same; the probabilities agree to the rounding
  // of window sums taken from prefix sums that start at another ping.
  std::mt19937 rng(23);
  std::vector<Ping> pings;
  std::vector<double> t_s;
  for (int i = 0; i < 120; ++i) {
    pings.push_back(noisy_ping(0.2 * i, rng));
    t_s.push_back(0.2 * i);
  }
  auto candidates_of = [&](std::size_t j) { return pings[j].candidates; };
  const auto small = decide_chain_run(CycleChainSettings{}, t_s, candidates_of, 7);
  const auto whole = decide_chain_run(CycleChainSettings{}, t_s, candidates_of, 1000);
  ASSERT_EQ(small.size(), whole.size());
  for (std::size_t i = 0; i < small.size(); ++i) {
    ASSERT_EQ(small[i].chain.has_value(), whole[i].chain.has_value()) << "ping " << i;
    ASSERT_TRUE(whole[i].chain) << "ping " << i << " of a 120-ping chain";
    EXPECT_NEAR(small[i].chain->wrong_cycle_probability, whole[i].chain->wrong_cycle_probability,
                1e-9 * whole[i].chain->wrong_cycle_probability)
        << "ping " << i;
    EXPECT_EQ(small[i].chain->resolved, whole[i].chain->resolved) << "ping " << i;
    EXPECT_EQ(small[i].chain->best, whole[i].chain->best) << "ping " << i;
    EXPECT_EQ(small[i].chain->window_pings, whole[i].chain->window_pings) << "ping " << i;
  }
}
