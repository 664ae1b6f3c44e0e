#include "scenario_text.hpp"

#include <usbl/core/errors.hpp>
#include <usbl/core/units.hpp>
#include <usbl/dsp/replica.hpp>
#include <usbl/dsp/wav_io.hpp>
#include <usbl/io/config.hpp>
#include <usbl/io/navigation_file.hpp>
#include <usbl/positioning/frames.hpp>
#include <usbl/positioning/rotations.hpp>
#include <usbl/simulation/outputs.hpp>
#include <usbl/simulation/simulator.hpp>

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <numeric>

using namespace usbl::simulation;
using usbl::simulation::test::kScenario;
using usbl::simulation::test::replace;
namespace pos = usbl::positioning;

namespace {

std::filesystem::path temp_dir(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() /
                   ("usbl_test_simulation_" + std::to_string(::getpid())) / name;
  std::filesystem::create_directories(dir);
  return dir;
}

// Frequency of a real tone from its zero crossings (linear interpolation between samples,
// least-squares line through crossing times): independent of the simulator's Doppler model.
double zero_crossing_frequency_hz(const std::vector<double>& t_s, const std::vector<double>& x) {
  std::vector<double> crossings_s;
  for (std::size_t k = 1; k < x.size(); ++k) {
    if ((x[k - 1] < 0.0) != (x[k] < 0.0)) {
      const double f = x[k - 1] / (x[k - 1] - x[k]);
      crossings_s.push_back(t_s[k - 1] + f * (t_s[k] - t_s[k - 1]));
    }
  }
  const double n = static_cast<double>(crossings_s.size());
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (std::size_t k = 0; k < crossings_s.size(); ++k) {
    const double i = static_cast<double>(k);
    sx += i;
    sy += crossings_s[k];
    sxx += i * i;
    sxy += i * crossings_s[k];
  }
  const double half_period_s = (n * sxy - sx * sy) / (n * sxx - sx * sx);
  return 1.0 / (2.0 * half_period_s);
}

}  // namespace

// Stationary vessel: every time has a closed form from plain geometry, computed here with
// the frame transforms of usbl::positioning (tested on their own in test_positioning).
TEST(Simulator, ArrivalTimesMatchTheClosedFormForAStationaryArray) {
  const auto scenario = parse_scenario(kScenario, "s.yaml");
  const ScenarioSimulator sim(scenario);
  const double c = scenario.sound_speed_mps;
  pos::VesselPose pose;
  pose.origin_local_m = {3.0, -4.0, 0.0};
  pose.attitude.heading_rad = usbl::core::deg_to_rad(30.0);
  const Eigen::Vector3d centre = pos::p_local_from_array(pose, scenario.installation, Eigen::Vector3d::Zero());
  ASSERT_EQ(sim.truth().size(), 6u);
  for (const auto& row : sim.truth()) {
    const auto& tc = scenario.transponders[row.transponder_index];
    const Eigen::Vector3d P = *tc.position_local_m;
    const double range_m = (P - centre).norm();
    const double t_reply_s = row.t_tx_s + range_m / c + tc.turnaround_s;
    // 1e-12 s: a few ulps of the ~0.1 s times; the fixed-point iteration has converged exactly.
    EXPECT_NEAR(row.t_reply_s, t_reply_s, 1e-12) << "reply starts one-way time + turnaround after t_tx";
    EXPECT_NEAR(row.t_rx_s, t_reply_s + range_m / c, 1e-12) << "round trip 2R/c + turnaround";
    EXPECT_NEAR(row.slant_range_m, range_m, 1e-9) << "Eq. 10 is exact for a stationary array";
    EXPECT_NEAR(row.doppler_factor, 1.0, 1e-12) << "no motion, no Doppler";
    const Eigen::Vector3d p_array = pos::p_array_from_local(pose, scenario.installation, P);
    EXPECT_NEAR(row.cos_x, p_array.x() / range_m, 1e-12);
    EXPECT_NEAR(row.cos_y, p_array.y() / range_m, 1e-12);
    for (int e = 0; e < 4; ++e) {
      const Eigen::Vector3d element =
          pos::p_local_from_array(pose, scenario.installation, scenario.elements_array_m.col(e));
      EXPECT_NEAR(row.t_rx_element_s[static_cast<std::size_t>(e)], t_reply_s + (P - element).norm() / c, 1e-12)
          << "element " << e + 1;
    }
  }
}

// The recorded samples are the waveform evaluated at the exact fractional delay.
TEST(Simulator, SamplesAreTheReplyAtTheExactFractionalDelay) {
  const auto scenario = parse_scenario(kScenario, "s.yaml");
  const ScenarioSimulator sim(scenario);
  std::vector<double> block;
  sim.render_block(0, block, /*with_noise=*/false);
  const auto& row = sim.truth()[0];
  const auto& spec = scenario.transponders[0].reply;
  const double fs = sim.sample_rate_hz();
  const double amplitude = row.amplitude_fs;
  double max_error = 0.0, max_value = 0.0;
  for (int e = 0; e < 4; ++e) {
    const double t_e = row.t_rx_element_s[static_cast<std::size_t>(e)];
    const auto n_first = static_cast<std::int64_t>(std::ceil(t_e * fs));
    for (std::int64_t n = n_first; n < n_first + 190; ++n) {
      const double expected = amplitude * usbl::dsp::reply_real(spec, static_cast<double>(n) / fs - t_e);
      const double got = block[static_cast<std::size_t>(n) * 4 + static_cast<std::size_t>(e)];
      max_error = std::max(max_error, std::abs(got - expected));
      max_value = std::max(max_value, std::abs(expected));
    }
  }
  // The amplitude varies with 1/r across the 0.3 m aperture: |dA/A| <= 0.3/R ~ 5e-3 relative.
  EXPECT_LT(max_error, 6e-3 * max_value) << "sample = A(r) Re s(t - t_e), only the amplitude's r differs";
  EXPECT_GT(max_value, 0.5 * amplitude);
}

// Moving straight toward (then away from) a transponder at speed v, a tone of f is received
// at f (1 + v_r / c) with v_r the closing speed along the line of sight.
TEST(Simulator, DopplerHasTheSignAndSizeOfTheClosingSpeed) {
  for (const double sign : {+1.0, -1.0}) {
    auto text = replace(kScenario, "  type: stationary\n  position_enu_m: [3.0, -4.0]\n  heading_deg: 30.0\n",
                        "  type: waypoints\n  points_enu_m: [[-400, 0], [400, 0]]\n  speed_mps: 5.0\n"
                        "  start_fraction: " + std::string(sign > 0 ? "0.25" : "0.75") + "\n");
    text = replace(text, "reply: {type: cw, f_hz: 18000, duration_s: 0.004}",
                   "reply: {type: cw, f_hz: 18000, duration_s: 0.060, taper_fraction: 0.1}");
    text = replace(text, "position_enu_m: [-20.0, 10.0, -30.0]", "position_enu_m: [150.0, 0.0, -30.0]");
    text = replace(text, "lever_arm_m: [0.3, -0.7, -2.0]", "lever_arm_m: [0.0, 0.0, -2.0]");
    const ScenarioSimulator sim(parse_scenario(text, "doppler.yaml"));
    // start_fraction 0.25 puts the vessel at (-200, 0) heading east toward the transponder at
    // x = 150; 0.75 at (200, 0) heading west, having passed it (the loop returns along y = 0).
    const auto& row = sim.truth()[1];
    ASSERT_EQ(row.transponder, "T2");
    const Eigen::Vector3d a = sim.point_local_m(-1, row.t_rx_s);
    const Eigen::Vector3d P(150.0, 0.0, -30.0);
    const Eigen::Vector3d v(sign > 0 ? 5.0 : -5.0, 0.0, 0.0);
    const double closing_mps = v.dot((P - a).normalized());
    EXPECT_GT(sign * closing_mps, 4.5);
    EXPECT_NEAR(row.doppler_factor - 1.0, closing_mps / 1500.0, 2e-6)
        << "d tau/dt = 1 + v_r/c to first order (second order ~ (v/c)^2 and the 2 m lever arm)";
    // Sample the noise-free pressure at 400 kHz over the flat part of the pulse.
    std::vector<double> t_s, x;
    const double t0 = row.t_rx_element_s[0] + 0.006, t1 = row.t_rx_element_s[0] + 0.054;
    for (double t = t0; t < t1; t += 1.0 / 400000.0) {
      t_s.push_back(t);
      x.push_back(sim.signal_fs(0, t));
    }
    const double f_hz = zero_crossing_frequency_hz(t_s, x);
    const double expected_shift_hz = 18000.0 * closing_mps / 1500.0;  // ~ +-60 Hz
    EXPECT_NEAR(f_hz - 18000.0, expected_shift_hz, 0.5)
        << "zero crossings over 48 ms fix the frequency to << 0.5 Hz; the shift is 60 Hz";
  }
}

TEST(Simulator, SampleFormatsRoundTripWithinQuantisation) {
  const std::vector<std::pair<std::string, double>> formats{
      {"pcm16", std::ldexp(1.0, -15)}, {"pcm24", std::ldexp(1.0, -23)}, {"float32", 1e-7}, {"float64", 1e-15}};
  for (const auto& [name, step] : formats) {
    const auto sim = ScenarioSimulator(parse_scenario(replace(kScenario, "sample_format: pcm16", "sample_format: " + name), "s.yaml"));
    const auto path = temp_dir("formats") / (name + ".wav");
    sim.write_recording(path);
    usbl::dsp::WavReader reader(path);
    ASSERT_EQ(reader.frame_count(), sim.frame_count());
    ASSERT_EQ(reader.channel_count(), 4);
    ASSERT_EQ(reader.sample_rate_hz(), 48000.0);
    std::vector<float> got(static_cast<std::size_t>(ScenarioSimulator::kBlockFrames) * 4);
    // PCM: libsndfile's clipping double->int conversion lands within one step (it need not
    // round to nearest), and its write and read scales may differ by one step per unit
    // amplitude (2^(b-1) - 1 against 2^(b-1)). Float files hold
    // float32 or better, but the reader returns float: 2^-24 relative.
    const bool pcm = name.rfind("pcm", 0) == 0;
    double worst_excess = -1.0;
    for (std::int64_t b = 0; b < sim.block_count(); ++b) {
      std::vector<double> expected;
      sim.render_block(b, expected);
      const auto frames = reader.read(got);
      ASSERT_EQ(static_cast<std::size_t>(frames) * 4, expected.size());
      for (std::size_t k = 0; k < expected.size(); ++k) {
        const double bound = pcm ? step + std::abs(expected[k]) * step + 1e-12 : 1.2e-7 * std::abs(expected[k]) + 1e-30;
        worst_excess = std::max(worst_excess, std::abs(got[k] - expected[k]) - bound);
      }
    }
    EXPECT_LE(worst_excess, 0.0) << name << ": a sample differs by more than the format's rounding";
  }
}

TEST(Simulator, NoiseHasTheConfiguredLevelAndSnrDefinition) {
  const auto scenario = parse_scenario(kScenario, "s.yaml");
  const ScenarioSimulator sim(scenario);
  std::vector<double> block;
  sim.render_block(0, block);
  std::vector<double> clean;
  sim.render_block(0, clean, false);
  double sum2 = 0.0;
  for (std::size_t k = 0; k < block.size(); ++k) sum2 += (block[k] - clean[k]) * (block[k] - clean[k]);
  const double rms = std::sqrt(sum2 / static_cast<double>(block.size()));
  // ~ 80 000 samples: relative standard error of an rms estimate is 1/sqrt(2N) ~ 0.25 %.
  EXPECT_NEAR(rms, 0.001, 0.001 * 0.01);
  // SNR = A^2 E_w / (4 sigma^2) at the reference range of 100 m (a transponder's own amplitude law).
  for (const auto& row : sim.truth()) {
    const auto& spec = scenario.transponders[row.transponder_index].reply;
    double energy = 0.0;
    for (int k = 0; k < 192; ++k) energy += std::pow(usbl::dsp::tukey_weight(k / 48000.0, spec.duration_s, spec.taper_fraction), 2);
    const double snr_db = 10 * std::log10(row.amplitude_fs * row.amplitude_fs * energy / (4e-6));
    EXPECT_NEAR(row.expected_snr_db, snr_db, 1e-9);
    const double spreading_db = 20 * std::log10(100.0 / row.range_at_rx_m);
    const double absorption_db = -sim.absorption_db_per_km()[row.transponder_index] * (row.range_at_rx_m - 100.0) / 1000.0;
    EXPECT_NEAR(row.expected_snr_db, 30.0 + spreading_db + absorption_db, 1e-9)
        << "30 dB at 100 m, spherical spreading and Thorp absorption elsewhere";
  }
}

TEST(Simulator, NavigationErrorsHaveTheRtkSigmas) {
  auto text = replace(kScenario, "navigation:\n  rate_hz: 20\n",
                      "navigation:\n  rate_hz: 1000\n  rtk: {horizontal_m: 0.01, horizontal_ppm: 1, vertical_m: 0.02, "
                      "vertical_ppm: 1}\n  attitude_sigma_deg: {heading: 0.05, pitch: 0.0, roll: 0.02}\n");
  text = replace(text, "count: 3", "count: 100");  // 20 s of navigation, 20 000 records
  const ScenarioSimulator sim(parse_scenario(text, "s.yaml"));
  const auto noisy = sim.navigation_records();
  const auto truth = sim.true_navigation_records();
  ASSERT_EQ(noisy.size(), truth.size());
  ASSERT_GT(noisy.size(), 19000u);
  double se = 0, su = 0, sh = 0, sp = 0, sr = 0;
  for (std::size_t k = 0; k < noisy.size(); ++k) {
    const Eigen::Vector3d d = noisy[k].origin_local_m - truth[k].origin_local_m;
    se += d.x() * d.x();
    su += d.z() * d.z();
    sh += std::pow(std::remainder(noisy[k].heading_deg - truth[k].heading_deg, 360.0), 2);
    sp += std::pow(noisy[k].pitch_deg - truth[k].pitch_deg, 2);
    sr += std::pow(noisy[k].roll_deg - truth[k].roll_deg, 2);
  }
  const double n = static_cast<double>(noisy.size());
  const double D = std::hypot(3.0, 4.0);  // vessel 5 m from the RTK base: 1 ppm is 5 um
  // 20 000 samples: an rms has a relative standard error of 0.5 %; allow 3 %.
  EXPECT_NEAR(std::sqrt(se / n), 0.010 + 1e-6 * D, 3e-4);
  EXPECT_NEAR(std::sqrt(su / n), 0.020 + 1e-6 * D, 6e-4);
  EXPECT_NEAR(std::sqrt(sh / n), 0.05, 1.5e-3);
  EXPECT_EQ(sp, 0.0);
  EXPECT_NEAR(std::sqrt(sr / n), 0.02, 6e-4);
}

TEST(Simulator, SurfaceReflectionArrivesLaterWithTheImageGeometry) {
  const auto text = replace(kScenario, "navigation:", "propagation:\n  surface_reflection: true\nnavigation:");
  const auto scenario = parse_scenario(text, "s.yaml");
  const ScenarioSimulator with(scenario);
  const ScenarioSimulator without(parse_scenario(kScenario, "s.yaml"));
  const auto& row = with.truth()[0];
  const Eigen::Vector3d P = *scenario.transponders[0].position_local_m;
  const Eigen::Vector3d image(P.x(), P.y(), -P.z());
  const Eigen::Vector3d e0 = with.point_local_m(0, row.t_rx_s);
  const double t_image = row.t_reply_s + (image - e0).norm() / 1500.0;
  // Just after the image path's start, the difference of the two recordings is the
  // reflected reply, inverted (coefficient -1).
  const double t = t_image + 0.001;
  const double reflected = with.signal_fs(0, t) - without.signal_fs(0, t);
  const double expected = -row.amplitude_fs * row.range_at_rx_m / (image - e0).norm() *
                          usbl::dsp::reply_real(scenario.transponders[0].reply, t - t_image);
  EXPECT_NEAR(reflected, expected, 0.01 * row.amplitude_fs) << "image source mirrored in the surface, R = -1";
}

TEST(Simulator, WritesEveryOutputFile) {
  const auto dir = temp_dir("outputs");
  const ScenarioSimulator sim(parse_scenario(kScenario, "s.yaml"));
  const auto files = write_simulation(sim, dir);
  for (const auto& p : {files.recording, files.navigation, files.system, files.ping_times, files.truth_csv,
                        files.truth_json, files.navigation_true}) {
    EXPECT_TRUE(std::filesystem::exists(p)) << p;
  }
  const auto config = usbl::io::load_system_config(files.system);
  EXPECT_EQ(config.installation.angles.heading_rad, 0.0);
  EXPECT_EQ(config.pings.times_s.size(), 3u);
  EXPECT_NEAR(config.pings.times_s[1], 0.22, 1e-12);
  const auto back = read_truth_csv(files.truth_csv);
  ASSERT_EQ(back.size(), sim.truth().size());
  EXPECT_NEAR(back[3].t_rx_s, sim.truth()[3].t_rx_s, 0.5e-9) << "truth.csv states times to 1 ns";
  EXPECT_EQ(back[3].t_rx_element_s.size(), 4u);
  const auto nav = usbl::io::read_navigation_csv(files.navigation);
  EXPECT_GE(nav.last_time_s(), sim.duration_s() - 1e-9);
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    EXPECT_EQ(entry.path().string().find(".tmp."), std::string::npos) << "no temporary file left: " << entry.path();
  }
}

TEST(Simulator, RejectsATransponderAboveTheSurface) {
  const auto text = replace(kScenario, "position_enu_m: [40.0, 25.0, -50.0]", "position_enu_m: [40.0, 25.0, 1.0]");
  EXPECT_THROW(ScenarioSimulator(parse_scenario(text, "s.yaml")), std::invalid_argument);
}

// A moving array hears the wavefront at each element at a different instant, so the element
// arrival differences are the plane-wave ones divided by 1 + v.u/c (u toward the source).
TEST(Simulator, MovingArrayCompressesTheTdoaByOnePlusVelocityOverC) {
  auto text = replace(kScenario, "  type: stationary\n  position_enu_m: [3.0, -4.0]\n  heading_deg: 30.0\n",
                      "  type: waypoints\n  points_enu_m: [[-400, 0], [400, 0]]\n  speed_mps: 10.0\n"
                      "  heading: fixed\n  heading_deg: 60.0\n  start_fraction: 0.25\n");
  text = replace(text, "lever_arm_m: [0.3, -0.7, -2.0]", "lever_arm_m: [0.0, 0.0, -2.0]");
  text = replace(text, "position_enu_m: [40.0, 25.0, -50.0]", "position_enu_m: [-150.0, 60.0, -50.0]");
  const auto scenario = parse_scenario(text, "tdoa.yaml");
  const ScenarioSimulator sim(scenario);
  const auto& row = sim.truth()[0];
  ASSERT_EQ(row.transponder, "T1");
  const Eigen::Vector3d v(10.0, 0.0, 0.0);  // east along the first leg
  const Eigen::Vector3d a = sim.point_local_m(-1, row.t_rx_s);
  const Eigen::Vector3d u = (*scenario.transponders[0].position_local_m - a).normalized();
  const auto pose = sim.trajectory().pose_at(row.t_rx_s);
  const Eigen::Matrix3d C_local_from_array =
      pos::C_local_from_vessel(pose.attitude) * pos::C_array_from_vessel(scenario.installation.angles).transpose();
  const Eigen::Vector3d baseline_13_local = C_local_from_array * (scenario.elements_array_m.col(0) - scenario.elements_array_m.col(2));
  const double plane_wave_s = -baseline_13_local.dot(u) / 1500.0;
  const double tdoa_13_s = row.t_rx_element_s[0] - row.t_rx_element_s[2];
  const double compression = 1.0 + v.dot(u) / 1500.0;
  EXPECT_GT(std::abs(v.dot(u)), 8.0) << "the geometry must make the effect large";
  // Remaining terms: curvature of the wavefront over the aperture, (d/R)^2 ~ 4e-6 relative.
  EXPECT_NEAR(tdoa_13_s, plane_wave_s / compression, 1e-5 * std::abs(plane_wave_s))
      << "tdoa = plane-wave tdoa / (1 + v.u/c); the uncompressed value differs by "
      << std::abs(plane_wave_s - plane_wave_s / compression) << " s";
  EXPECT_GT(std::abs(tdoa_13_s - plane_wave_s), 4e-3 * std::abs(plane_wave_s));
}

TEST(Simulator, ATransponderFarFromTheTrackIsRefusedBeforeAnySampleIsWritten) {
  // 1e9 m away the reply arrives after 6.7e5 s: 1.3e11 samples at 48 kHz x 4 channels.
  const Scenario s = parse_scenario(
      replace(kScenario, "position_enu_m: [40.0, 25.0, -50.0]", "position_enu_m: [1e9, 25.0, -50.0]"), "s.yaml");
  try {
    const ScenarioSimulator simulator(s);
    FAIL() << "a recording of " << simulator.frame_count() << " frames was accepted";
  } catch (const usbl::core::InputError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("s.yaml: transponders: the last reply arrives at ", 0), 0u) << e.what();
  }
}
