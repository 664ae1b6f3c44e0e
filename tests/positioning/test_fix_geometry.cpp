#include <usbl/positioning/fix_geometry.hpp>

#include <gtest/gtest.h>

#include <numbers>
#include <random>

using namespace usbl::positioning;

TEST(FixGeometry, SlantRangeFromRoundTripWithTurnaround) {
  // 100 m at 1500 m/s: 2*100/1500 s of travel plus 10 ms turnaround.
  const double t_rx_s = 0.05 + 0.010 + 2.0 * 100.0 / 1500.0;
  EXPECT_NEAR(slant_range_m(1500.0, 0.05, t_rx_s, 0.010), 100.0, 1e-12);
  EXPECT_NEAR(reply_arrival_s(1500.0, 0.05, 100.0, 0.010), t_rx_s, 1e-15);
}

TEST(FixGeometry, PositionInArrayHasZBelow) {
  const auto p = position_array_m(100.0, 0.6, 0.0);
  ASSERT_TRUE(p);
  EXPECT_NEAR(p->x(), 60.0, 1e-12);
  EXPECT_NEAR(p->z(), -80.0, 1e-12) << "z up, transponder below: z < 0 (Eq. 18 printed sign is wrong)";
  EXPECT_FALSE(position_array_m(100.0, 0.8, 0.8)) << "cos_x^2 + cos_y^2 > 1 has no real direction";
  EXPECT_FALSE(position_array_m(-1.0, 0.1, 0.1)) << "non-positive range";
}

TEST(FixGeometry, Eq20AgreesWithEq18AndRoundTrips) {
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> az(-std::numbers::pi, std::numbers::pi), dep(0.01, 1.5), r(1, 5000);
  for (int k = 0; k < 500; ++k) {
    const SlantAzimuthPitch sap{r(rng), az(rng), dep(rng)};
    const Eigen::Vector3d p = position_from_slant_azimuth_pitch(sap);
    const auto q = position_array_m(sap.slant_range_m, p.x() / sap.slant_range_m, p.y() / sap.slant_range_m);
    ASSERT_TRUE(q);
    EXPECT_LT((*q - p).norm(), 1e-9 * sap.slant_range_m);
    const auto back = slant_azimuth_pitch_from_position(p);
    EXPECT_NEAR(back.slant_range_m, sap.slant_range_m, 1e-9 * sap.slant_range_m);
    EXPECT_NEAR(back.azimuth_rad, sap.azimuth_rad, 1e-9);
    EXPECT_NEAR(back.depression_rad, sap.depression_rad, 1e-9);
    // Eq. 19 azimuth is from +x; Eq. 20's is from +y: they sum to pi/2 modulo 2 pi.
    const double eq19 = horizontal_azimuth_from_x_rad(p.x(), p.y());
    EXPECT_NEAR(std::remainder(eq19 + sap.azimuth_rad - std::numbers::pi / 2, 2 * std::numbers::pi), 0.0, 1e-9);
  }
}

TEST(FixGeometry, PositiveHalfSpaceMirrorsZOnly) {
  const auto below = usbl::positioning::position_array_m(100.0, 0.3, -0.4);
  const auto above =
      usbl::positioning::position_array_m(100.0, 0.3, -0.4, usbl::positioning::TargetHalfSpace::positive_z);
  ASSERT_TRUE(below && above);
  EXPECT_DOUBLE_EQ(above->x(), below->x());
  EXPECT_DOUBLE_EQ(above->y(), below->y());
  EXPECT_DOUBLE_EQ(above->z(), -below->z());
  EXPECT_GT(above->z(), 0.0) << "positive_z: the transponder above the array plane";
}
