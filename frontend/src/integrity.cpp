#include <usbl/frontend/integrity.hpp>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <sstream>
#include <stdexcept>

namespace usbl::frontend {
namespace {
double wrap_rad(double angle_rad) {
  return std::remainder(angle_rad, 2.0 * std::numbers::pi);
}

bool usable_for_marking(positioning::FixStatus status) {
  // Statuses that already say the fix is unusable keep their more specific reason.
  return status == positioning::FixStatus::ok || status == positioning::FixStatus::ambiguous ||
         status == positioning::FixStatus::inconsistent_phases || status == positioning::FixStatus::low_snr;
}

/// The samples a fix's reply can touch: from the interrogation to the end of the reply.
std::pair<double, double> fix_span_s(const positioning::Fix& fix, const io::SystemConfig& config) {
  double duration_s = 0.0;
  for (const auto& t : config.transponders) {
    if (t.id == fix.transponder) duration_s = t.reply.duration_s;
  }
  return {fix.t_tx_s, (fix.t_rx_s ? *fix.t_rx_s : fix.t_tx_s) + duration_s};
}
}  // namespace

double cross_phase_closure_rad(const array::ArrayGeometry& geometry, const array::CrossPairs& cross,
                               const std::vector<double>& plane_phase_rad,
                               const Eigen::Ref<const Eigen::Vector3d>& u_array, double k_rad_per_m) {
  const auto at = [&](int index) { return plane_phase_rad[static_cast<std::size_t>(index)]; };
  const auto p = [&](int index) { return geometry.element_array_m(index); };
  const double measured = at(cross.pair_13.i) + at(cross.pair_13.j) - at(cross.pair_24.i) - at(cross.pair_24.j);
  const Eigen::Vector3d asymmetry = p(cross.pair_13.i) + p(cross.pair_13.j) - p(cross.pair_24.i) - p(cross.pair_24.j);
  return wrap_rad(measured - k_rad_per_m * asymmetry.dot(u_array));
}

double peak_flatness(std::span<const std::complex<float>> capture, std::span<const unsigned char> have, int channels,
                     std::int64_t offset_slots) {
  const auto c = static_cast<std::size_t>(channels);
  const auto slots = static_cast<std::int64_t>(have.size());
  double sum = 0.0;
  int used = 0;
  for (std::size_t ch = 0; ch < c; ++ch) {
    std::int64_t best = -1;
    float best_power = -1.0f;
    for (std::int64_t s = 0; s < slots; ++s) {
      if (!have[static_cast<std::size_t>(s)]) continue;
      const float power = std::norm(capture[static_cast<std::size_t>(s) * c + ch]);
      if (power > best_power) {
        best_power = power;
        best = s;
      }
    }
    const std::int64_t before = best - offset_slots, after = best + offset_slots;
    if (best < 0 || before < 0 || after >= slots || !have[static_cast<std::size_t>(before)] ||
        !have[static_cast<std::size_t>(after)] || !(best_power > 0.0f)) {
      continue;
    }
    sum += (std::norm(capture[static_cast<std::size_t>(before) * c + ch]) +
            std::norm(capture[static_cast<std::size_t>(after) * c + ch])) /
           (2.0 * static_cast<double>(best_power));
    ++used;
  }
  return used > 0 ? sum / used : std::nan("");
}

double capture_floor(std::span<const std::complex<float>> capture, std::span<const unsigned char> have, int channels) {
  const auto c = static_cast<std::size_t>(channels);
  double sum = 0.0;
  int used = 0;
  for (std::size_t ch = 0; ch < c; ++ch) {
    float lowest = std::numeric_limits<float>::infinity(), highest = 0.0f;
    for (std::size_t s = 0; s < have.size(); ++s) {
      if (!have[s]) continue;
      const float power = std::norm(capture[s * c + ch]);
      lowest = std::min(lowest, power);
      highest = std::max(highest, power);
    }
    if (!(highest > 0.0f)) continue;
    sum += static_cast<double>(lowest) / static_cast<double>(highest);
    ++used;
  }
  return used > 0 ? sum / used : std::nan("");
}

SampleIntegrityMonitor::SampleIntegrityMonitor(int channel_count, double sample_rate_hz, float absurd_limit,
                                               bool within_full_scale)
    : channels_(channel_count),
      sample_rate_hz_(sample_rate_hz),
      absurd_limit_(absurd_limit),
      skip_absurd_scan_(within_full_scale && absurd_limit >= 1.0f) {
  if (channel_count < 2)
    throw std::invalid_argument("SampleIntegrityMonitor: channel_count must be >= 2, got " +
                                std::to_string(channel_count));
  if (!(sample_rate_hz > 0.0)) throw std::invalid_argument("SampleIntegrityMonitor: sample rate must be positive");
  if (!(absurd_limit > 0.0f)) throw std::invalid_argument("SampleIntegrityMonitor: absurd_limit must be positive");
}

void SampleIntegrityMonitor::observe(std::span<float> interleaved, std::int64_t first_frame) {
  const auto c = static_cast<std::size_t>(channels_);
  const std::size_t frames = interleaved.size() / c;
  // A branch-free scan first (it vectorises): absurd samples are rare, and the loop that
  // records them costs a noticeable part of a whole run when run on every sample.
  // On the bit patterns: for finite non-negative floats the order of the patterns (as signed
  // integers) is the order of the values, and integer compares vectorise where the float ones
  // here did not. A NaN also passes this test; the loop below decides on the floats.
  const auto limit_bits = std::bit_cast<std::int32_t>(absurd_limit_);
  std::int32_t absurd_seen = 0;
  if (!skip_absurd_scan_) {
    for (std::size_t j = 0; j < frames * c; ++j) {
      const std::int32_t magnitude_bits = std::bit_cast<std::int32_t>(interleaved[j]) & 0x7fffffff;
      absurd_seen |= static_cast<std::int32_t>(magnitude_bits > limit_bits);
    }
  }
  const bool any_absurd = absurd_seen != 0;
  for (std::size_t j = 0; j < frames * c && any_absurd; ++j) {
    if (std::abs(interleaved[j]) > absurd_limit_) {
      if (absurd_frames_.size() < 100000) {
        absurd_frames_.emplace_back(first_frame + static_cast<std::int64_t>(j / c), static_cast<int>(j % c));
      }
      interleaved[j] = 0.0f;
    }
  }
  ++blocks_seen_;
  for (int a = 0; a < channels_; ++a) {
    for (int b = a + 1; b < channels_; ++b) {
      bool identical = true, silent = true;
      for (std::size_t n = 0; n < frames && identical; ++n) {
        const float x = interleaved[n * c + static_cast<std::size_t>(a)];
        identical = x == interleaved[n * c + static_cast<std::size_t>(b)];
        silent = silent && x == 0.0f;
      }
      // Two real channels never agree sample for sample over a block; digital silence does.
      if (identical && !silent && frames > 0) {
        identical_.push_back({first_frame, static_cast<std::int64_t>(frames), a, b});
      }
    }
  }
}

std::vector<std::string> SampleIntegrityMonitor::apply(std::vector<positioning::Fix>& fixes,
                                                       const io::SystemConfig& config) const {
  std::vector<std::string> warnings;
  std::vector<std::pair<int, int>> pairs_reported;
  std::size_t duplicate_fixes = 0, bad_fixes = 0;
  for (auto& fix : fixes) {
    if (!usable_for_marking(fix.status)) continue;
    const auto [begin_s, end_s] = fix_span_s(fix, config);
    for (const auto& block : identical_) {
      const double block_begin_s = static_cast<double>(block.first_frame) / sample_rate_hz_;
      const double block_end_s = static_cast<double>(block.first_frame + block.frame_count) / sample_rate_hz_;
      if (block_end_s < begin_s || block_begin_s > end_s) continue;
      fix.status = positioning::FixStatus::duplicate_channel;
      ++duplicate_fixes;
      if (std::find(pairs_reported.begin(), pairs_reported.end(), std::pair{block.channel_a, block.channel_b}) ==
          pairs_reported.end()) {
        pairs_reported.emplace_back(block.channel_a, block.channel_b);
      }
      break;
    }
    if (fix.status == positioning::FixStatus::duplicate_channel) continue;
    for (const auto& [frame, channel] : absurd_frames_) {
      const double t_s = static_cast<double>(frame) / sample_rate_hz_;
      if (t_s < begin_s || t_s > end_s) continue;
      fix.status = positioning::FixStatus::bad_sample;
      ++bad_fixes;
      break;
    }
  }
  for (const auto& [a, b] : pairs_reported) {
    std::ostringstream m;
    m << "channels " << a + 1 << " and " << b + 1 << " hold identical samples (a copied channel?); " << duplicate_fixes
      << " fixes are duplicate_channel";
    warnings.push_back(m.str());
  }
  if (!absurd_frames_.empty()) {
    std::ostringstream m;
    m << absurd_frames_.size() << " absurd samples (beyond " << absurd_limit_ << " x full scale; first at frame "
      << absurd_frames_.front().first << ", channel " << absurd_frames_.front().second + 1 << ") were zeroed; "
      << bad_fixes << " fixes are bad_sample";
    warnings.push_back(m.str());
  }
  return warnings;
}

std::vector<std::string> closure_warnings(const std::vector<positioning::Fix>& fixes, const io::SystemConfig& config) {
  std::size_t failed = 0, detected = 0;
  // Per pair: how far its phase is from 2 pi f0 times its time difference, summed over the
  // failed pings; an inverted element puts pi into the pair it belongs to.
  double residual_13 = 0.0, residual_24 = 0.0;
  for (const auto& fix : fixes) {
    if (fix.status == positioning::FixStatus::ok) ++detected;
    if (fix.status != positioning::FixStatus::inconsistent_phases) continue;
    ++failed;
    ++detected;
    double f0_hz = 0.0;
    for (const auto& t : config.transponders) {
      if (t.id == fix.transponder) f0_hz = t.reply.centre_frequency_hz();
    }
    const auto residual = [&](const std::optional<double>& phase, const std::optional<double>& tdoa) {
      if (!phase || !tdoa) return 0.0;
      const double omega_tau = 2.0 * std::numbers::pi * f0_hz * *tdoa;
      return std::min(std::abs(wrap_rad(*phase - omega_tau)), std::abs(wrap_rad(*phase + omega_tau)));
    };
    residual_13 += residual(fix.phase_13_rad, fix.tdoa_13_s);
    residual_24 += residual(fix.phase_24_rad, fix.tdoa_24_s);
  }
  std::vector<std::string> warnings;
  for (const auto& t : config.transponders) {
    std::size_t mismatched = 0, seen = 0;
    for (const auto& fix : fixes) {
      if (fix.transponder != t.id) continue;
      mismatched += fix.status == positioning::FixStatus::replica_mismatch ? 1 : 0;
      seen += fix.status == positioning::FixStatus::ok || fix.status == positioning::FixStatus::replica_mismatch;
    }
    if (mismatched >= 3 && static_cast<double>(mismatched) >= 0.05 * static_cast<double>(seen)) {
      warnings.push_back(std::to_string(mismatched) + " of " + std::to_string(seen) +
                         " detected fixes of transponder " + t.id +
                         " have an uncompressed matched-filter peak (replica_mismatch): its replies are not "
                         "the configured reply (a sweep reversed: f_start_hz and f_end_hz swapped?)");
    }
  }
  if (failed < 3 || static_cast<double>(failed) < 0.05 * static_cast<double>(detected)) return warnings;
  std::ostringstream m;
  m << failed << " of " << detected << " detected fixes fail the phase closure of the cross (inconsistent_phases)";
  const auto cross = config.geometry().cross_pairs();
  if (cross) {
    const bool pair_13 = residual_13 >= residual_24;
    const auto& pair = pair_13 ? cross->pair_13 : cross->pair_24;
    m << "; suspect channel " << pair.i + 1 << " or " << pair.j + 1
      << " (inverted polarity or a crossed wire), or a reply that is not the configured one (reversed sweep)";
  }
  warnings.push_back(m.str());
  return warnings;
}

}  // namespace usbl::frontend
