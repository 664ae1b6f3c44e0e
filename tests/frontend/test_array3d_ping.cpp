// The front end with a 3-D array: recordings of the 5-element pyramid with transponders
// above and below the array plane.
#include "../common/synth_recording.hpp"

#include <usbl/array/cycle_resolution.hpp>
#include <usbl/dsp/replica.hpp>
#include <usbl/frontend/ping_processor.hpp>
#include <usbl/io/config.hpp>

#include <gtest/gtest.h>
#include <Eigen/Geometry>

#include <cmath>
#include <string>
#include <vector>

namespace {

using usbl::positioning::FixStatus;

const char* kPyramidConfig = R"(sound_speed_mps: 1500.0
array:
  elements_m: [[0.0223, 0.0223, -0.0147], [-0.0223, 0.0223, -0.0147], [-0.0223, -0.0223, -0.0147],
               [0.0223, -0.0223, -0.0147], [0, 0, 0.0588]]
installation: {heading_deg: 0, pitch_deg: 0, roll_deg: 0, lever_arm_m: [0, 0, 0]}
transponders:
  - id: T1
    reply: {type: lfm, f_start_hz: 20000, f_end_hz: 24000, duration_s: 0.004}
    turnaround_s: 0.010
pings: {first_s: 0.05, interval_s: 0.25}
)";

TEST(PingProcessor3d, PyramidPlacesTranspondersAboveAndBelow) {
  const auto config = usbl::io::parse_system_config(kPyramidConfig, "pyramid.yaml");
  ASSERT_FALSE(config.geometry().is_planar());
  const double rate_hz = 96000.0, sigma = 0.01;
  // 35 dB per element: the bound's angle sigma is about 4 mrad (docs/geometry.md).
  const double snr = std::pow(10.0, 3.5);
  const double amplitude = std::sqrt(snr / usbl::test::expected_snr(config.transponders[0].reply, rate_hz, 1.0, sigma));
  std::vector<usbl::test::SynthReply> replies;
  const std::vector<Eigen::Vector3d> directions{
      usbl::test::direction(20.0, 60.0),   usbl::test::direction(110.0, 15.0), usbl::test::direction(200.0, -30.0),
      usbl::test::direction(290.0, -75.0), usbl::test::direction(45.0, 3.0),   usbl::test::direction(300.0, -3.0)};
  for (std::size_t p = 0; p < directions.size(); ++p) {
    const double k = static_cast<double>(p);
    replies.push_back({0, 0.05 + 0.25 * k, (30.0 + 15.0 * k) * directions[p], amplitude});
  }
  const auto rec =
      usbl::test::synthesise(config, rate_hz, 0.05 + 0.25 * static_cast<double>(directions.size()), replies, sigma, 17);
  usbl::frontend::PingProcessor processor(config, rate_hz, 5, rec.frames);
  processor.push(rec.interleaved);
  const auto fixes = processor.finish();
  ASSERT_EQ(fixes.size(), directions.size());
  const double rms_frequency_hz = usbl::dsp::waveform_moments(config.transponders[0].reply).rms_frequency_hz;
  for (std::size_t p = 0; p < fixes.size(); ++p) {
    const auto& f = fixes[p];
    ASSERT_EQ(f.status, FixStatus::ok) << "ping " << p;
    const Eigen::Vector3d truth = replies[p].p_array_m;
    const Eigen::Vector3d u = f.p_array_m->normalized();
    const double bound_rad = std::sqrt(
        usbl::array::direction_crb(config.geometry(), truth.normalized(), snr, rms_frequency_hz, 1500.0).trace());
    const double angle_rad = std::atan2(u.cross(truth.normalized()).norm(), u.dot(truth.normalized()));
    // 5 sigma of a 2-dof angle error: exceeded with probability exp(-12.5) per fix.
    EXPECT_LT(angle_rad, 5.0 * bound_rad) << "ping " << p << ": the bound is " << bound_rad << " rad";
    EXPECT_EQ(f.p_array_m->z() > 0.0, truth.z() > 0.0) << "ping " << p << " on the wrong side of the array";
    // Range: a 4 kHz band at 35 dB times 5 elements, far below 5 mm.
    EXPECT_NEAR(f.p_array_m->norm(), truth.norm(), 0.005) << "ping " << p;
    EXPECT_FALSE(f.tdoa_13_s.has_value()) << "not a cross";
  }
}

}  // namespace
