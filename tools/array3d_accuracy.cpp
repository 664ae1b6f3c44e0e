// Validation of 3-D arrays (docs/geometry.md): the 5-element pyramid of small commercial
// heads, Monte-Carlo recordings with exact fractional delays of a spherical wavefront,
// processed by the PingProcessor, compared with the truth.
//
//   array3d_accuracy [--pings N] [--seed S] [--rate HZ] [--snr DB[,DB...]]
//
// Array: 4 elements at (+-0.0223, +-0.0223, -0.0147) m, one at (0, 0, 0.0588) m. Transponder:
// LFM 20-24 kHz, 4 ms, Tukey 0.2. For each per-element post-matched-filter SNR, N pings with
// directions uniform over the whole sphere (half above, half below the array) and ranges
// 20-150 m, in recordings of 200 pings. Prints per SNR the fraction of ok / ambiguous /
// wrong-cycle (angle error > 8 sigma of the bound) / other fixes, the half-space errors (an ok
// fix nearer the truth's mirror image in the array plane than the truth, with the truth more
// than 5 sigma out of the plane), and the mean squared angle error of the ok fixes over the
// Cramer-Rao bound (array::direction_crb, per fix). Exit status 1 if, at an SNR where at least
// 95 % of the fixes are ok, the rms angle error exceeds 1.2x the bound's, any fix is on the
// wrong side, or any ok fix has a wrong cycle.
#include <usbl/array/cycle_resolution.hpp>
#include <usbl/core/units.hpp>
#include <usbl/dsp/replica.hpp>
#include <usbl/frontend/ping_processor.hpp>
#include <usbl/io/config.hpp>
#include <usbl/positioning/fixes.hpp>

#include <Eigen/Geometry>
#include <cmath>
#include <complex>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <random>
#include <string>
#include <vector>

namespace {

using namespace usbl;

const char* kConfig = R"(sound_speed_mps: 1500.0
array:
  elements_m: [[0.0223, 0.0223, -0.0147], [-0.0223, 0.0223, -0.0147], [-0.0223, -0.0223, -0.0147],
               [0.0223, -0.0223, -0.0147], [0, 0, 0.0588]]
installation: {heading_deg: 0, pitch_deg: 0, roll_deg: 0, lever_arm_m: [0, 0, 0]}
transponders:
  - id: T1
    reply: {type: lfm, f_start_hz: 20000, f_end_hz: 24000, duration_s: 0.004}
    turnaround_s: 0.010
pings: {first_s: 0.02, interval_s: 0.25}
processing: {detection_threshold_db: 13.0, min_snr_db: 15.0}
)";

constexpr int kBatchPings = 200;

struct Truth {
  Eigen::Vector3d u;
  double range_m = 0.0;
};

struct Tally {
  int total = 0, ok = 0, ambiguous = 0, wrong = 0, other = 0, wrong_side = 0, out_of_plane = 0;
  double sum_ratio = 0.0, sum_err2 = 0.0, sum_bound = 0.0;
};

double angle_rad(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

// One recording of `pings` pings at per-element SNR `snr`; fixes tallied against the truth.
void run_batch(const io::SystemConfig& config, double rate_hz, int pings, double snr, std::mt19937_64& rng, Tally& s) {
  const auto geometry = config.geometry();
  const auto& tr = config.transponders[0];
  const double c = config.sound_speed_mps, sigma = 0.01;
  const int channels = geometry.element_count();
  double energy = 0.0;
  for (const auto& v : dsp::make_replica(tr.reply, rate_hz)) energy += std::norm(std::complex<double>(v));
  const double amplitude = std::sqrt(snr * 4.0 * sigma * sigma / energy);
  const double rms_frequency_hz = dsp::waveform_moments(tr.reply).rms_frequency_hz;
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  std::normal_distribution<double> normal(0.0, 1.0);
  const double duration_s = config.pings.first_s + config.pings.interval_s * pings;
  const auto frames = static_cast<std::int64_t>(duration_s * rate_hz);
  std::vector<float> samples(static_cast<std::size_t>(frames * channels));
  std::vector<Truth> truth;
  for (int p = 0; p < pings; ++p) {
    Truth t;
    // Named draws (z, y, x, as GCC 12 evaluated the three constructor arguments, whose order
    // C++ leaves unspecified): one set of directions for a seed on every compiler.
    const double uz = normal(rng);
    const double uy = normal(rng);
    const double ux = normal(rng);
    t.u = Eigen::Vector3d(ux, uy, uz).normalized();
    t.range_m = 20.0 + 130.0 * uniform(rng);
    truth.push_back(t);
    const double t_tx = *config.pings.time_of_ping_s(static_cast<std::size_t>(p));
    for (int ch = 0; ch < channels; ++ch) {
      // Spherical wave: the reply leaves the transponder at t_tx + turnaround + R/c.
      const double path_m = (t.range_m * t.u - geometry.element_array_m(ch)).norm();
      const double t_i = t_tx + tr.turnaround_s + (t.range_m + path_m) / c;
      const auto first = core::first_sample_at_or_after(t_i, rate_hz);
      const auto last = std::min(frames, core::first_sample_at_or_after(t_i + tr.reply.duration_s, rate_hz) + 1);
      for (std::int64_t n = first; n < last; ++n) {
        samples[static_cast<std::size_t>(n * channels + ch)] += static_cast<float>(
            amplitude * dsp::reply_real(tr.reply, core::samples_to_seconds(static_cast<double>(n), rate_hz) - t_i));
      }
    }
  }
  for (auto& v : samples) v += static_cast<float>(sigma * normal(rng));
  frontend::PingProcessor processor(config, rate_hz, channels, frames);
  processor.push(samples);
  for (const auto& f : processor.finish()) {
    const auto& t = truth[static_cast<std::size_t>(f.ping)];
    ++s.total;
    if (f.status == positioning::FixStatus::ambiguous) {
      ++s.ambiguous;
      continue;
    }
    if (f.status != positioning::FixStatus::ok) {
      ++s.other;
      continue;
    }
    const Eigen::Vector3d u = f.p_array_m->normalized();
    const Eigen::Matrix3d bound = array::direction_crb(geometry, t.u, snr, rms_frequency_hz, c);
    const double err = angle_rad(u, t.u);
    if (err > 8.0 * std::sqrt(bound.trace())) {
      ++s.wrong;
      continue;
    }
    ++s.ok;
    s.sum_ratio += err * err / bound.trace();
    s.sum_err2 += err * err;
    s.sum_bound += bound.trace();
    // Out of the plane by more than 5 sigma of u_z: the side is measurable.
    if (std::abs(t.u.z()) > 5.0 * std::sqrt(bound(2, 2))) {
      ++s.out_of_plane;
      const Eigen::Vector3d mirror(t.u.x(), t.u.y(), -t.u.z());
      if (angle_rad(u, mirror) < err) ++s.wrong_side;
    }
  }
}

}  // namespace

int main(int argc, char** argv) {
  int pings = 2000;
  unsigned seed = 2026;
  double rate_hz = 96000.0;
  std::vector<double> snrs_db{15.0, 20.0, 25.0, 30.0, 35.0, 40.0};
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string key = argv[i];
    if (key == "--pings")
      pings = std::atoi(argv[i + 1]);
    else if (key == "--seed")
      seed = static_cast<unsigned>(std::atoi(argv[i + 1]));
    else if (key == "--rate")
      rate_hz = std::atof(argv[i + 1]);
    else if (key == "--snr") {
      snrs_db.clear();
      std::string list = argv[i + 1];
      for (std::size_t at = 0; at <= list.size();) {
        const std::size_t comma = std::min(list.find(',', at), list.size());
        snrs_db.push_back(std::atof(list.substr(at, comma - at).c_str()));
        at = comma + 1;
      }
    } else {
      std::cerr << "array3d_accuracy: unknown option " << key << "\n";
      return 2;
    }
  }
  const auto config = io::parse_system_config(kConfig, "array3d_accuracy");
  std::mt19937_64 rng(seed);
  std::printf("3-D array accuracy: 5-element pyramid, LFM 20-24 kHz 4 ms, rate %.0f Hz, %d pings per SNR, seed %u\n\n",
              rate_hz, pings, seed);
  std::printf(
      "| SNR dB | fixes | ok | ambiguous | wrong cycle | other | out of plane > 5 sigma | wrong side | "
      "mean err^2/CRB | rms err mrad | rms CRB mrad | rms err / rms CRB |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  bool pass = true;
  for (const double snr_db : snrs_db) {
    const double snr = std::pow(10.0, snr_db / 10.0);
    Tally s;
    for (int done = 0; done < pings; done += kBatchPings) {
      run_batch(config, rate_hz, std::min(kBatchPings, pings - done), snr, rng, s);
    }
    const double n = s.total, m = std::max(s.ok, 1);
    const double rms_err = std::sqrt(s.sum_err2 / m), rms_bound = std::sqrt(s.sum_bound / m);
    std::printf("| %.0f | %d | %.4f | %.4f | %.4f | %.4f | %d | %d | %.3f | %.3f | %.3f | %.3f |\n", snr_db, s.total,
                s.ok / n, s.ambiguous / n, s.wrong / n, s.other / n, s.out_of_plane, s.wrong_side, s.sum_ratio / m,
                1e3 * rms_err, 1e3 * rms_bound, rms_err / rms_bound);
    std::fflush(stdout);
    if (s.ok >= 0.95 * n && (rms_err > 1.2 * rms_bound || s.wrong_side > 0 || s.wrong > 0)) pass = false;
  }
  std::printf("\nacceptance (where >= 95 %% ok: rms angle error <= 1.2 x CRB, no wrong side, no wrong cycle): %s\n",
              pass ? "PASS" : "FAIL");
  return pass ? 0 : 1;
}
