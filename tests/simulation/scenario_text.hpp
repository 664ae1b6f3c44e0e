#pragma once
// A small scenario used by several tests; `replace()` edits one line of it.
#include <gtest/gtest.h>

#include <string>

namespace usbl::simulation::test {

inline const char* kScenario = R"(name: unit
seed: 5
sound_speed_mps: 1500.0
array:
  cross_spacing_m: 0.3
installation:
  heading_deg: 2.0
  pitch_deg: -1.0
  roll_deg: 1.5
  lever_arm_m: [0.3, -0.7, -2.0]
transponders:
  - id: T1
    reply: {type: lfm, f_start_hz: 10000, f_end_hz: 14000, duration_s: 0.004}
    turnaround_s: 0.010
    position_enu_m: [40.0, 25.0, -50.0]
  - id: T2
    reply: {type: cw, f_hz: 18000, duration_s: 0.004}
    turnaround_s: 0.015
    position_enu_m: [-20.0, 10.0, -30.0]
pings:
  first_s: 0.02
  interval_s: 0.2
  count: 3
track:
  type: stationary
  position_enu_m: [3.0, -4.0]
  heading_deg: 30.0
recording:
  sample_rate_hz: 48000
  sample_format: pcm16
  tail_s: 0.01
noise:
  rms_fs: 0.001
  snr_db: 30
  reference_range_m: 100
navigation:
  rate_hz: 20
)";

inline std::string replace(std::string text, const std::string& from, const std::string& to) {
  const auto pos = text.find(from);
  EXPECT_NE(pos, std::string::npos) << from;
  if (pos == std::string::npos) return text;
  return text.replace(pos, from.size(), to);
}

}  // namespace usbl::simulation::test
