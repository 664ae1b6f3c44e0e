#include <usbl/positioning/rotations.hpp>

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

using namespace usbl::positioning;
using namespace usbl::core;

namespace {
constexpr double kRoundOff = 1e-12;  // a few ulps of products of unit-magnitude terms

InstallationAngles random_angles(std::mt19937& rng, double max_deg) {
  std::uniform_real_distribution<double> u(-max_deg, max_deg);
  return {deg_to_rad(u(rng)), deg_to_rad(u(rng)), deg_to_rad(u(rng))};
}
}  // namespace

TEST(Rotations, SingleAxisMatricesAreThePapersEquations) {
  const double a = deg_to_rad(2.0), c = std::cos(a), s = std::sin(a);
  Eigen::Matrix3d eq32, eq33, roll_corrected;
  eq32 << c, s, 0, -s, c, 0, 0, 0, 1;
  eq33 << 1, 0, 0, 0, c, s, 0, -s, c;
  roll_corrected << c, 0, s, 0, 1, 0, -s, 0, c;  // conventions.md, Eq. 34 with sin flipped
  EXPECT_TRUE(C_array_from_vessel_heading(a).isApprox(eq32, kRoundOff)) << "Eq. 32";
  EXPECT_TRUE(C_array_from_vessel_pitch(a).isApprox(eq33, kRoundOff)) << "Eq. 33";
  EXPECT_TRUE(C_array_from_vessel_roll(a).isApprox(roll_corrected, kRoundOff)) << "corrected Eq. 34";
}

TEST(Rotations, PositiveAnglesTurnAxesAsThePaperDefines) {
  // Positive heading turns +Y toward -X: the vessel's bow axis seen in U leans to +X? No:
  // the *array's* +Y axis, expressed in B, is C_U^B e_y; it must lean toward -X of B.
  const double a = deg_to_rad(5.0);
  const Eigen::Vector3d y_of_array_in_vessel = C_array_from_vessel_heading(a).transpose() * Eigen::Vector3d::UnitY();
  EXPECT_LT(y_of_array_in_vessel.x(), 0.0) << "positive heading turns +Y toward -X";
  const Eigen::Vector3d y_pitch = C_array_from_vessel_pitch(a).transpose() * Eigen::Vector3d::UnitY();
  EXPECT_GT(y_pitch.z(), 0.0) << "positive pitch turns +Y toward +Z";
  const Eigen::Vector3d x_roll = C_array_from_vessel_roll(a).transpose() * Eigen::Vector3d::UnitX();
  EXPECT_GT(x_roll.z(), 0.0) << "positive roll turns +X toward +Z";
}

TEST(Rotations, CombinedMatrixIsOrthonormalWithUnitDeterminantOverManySamples) {
  std::mt19937 rng(1);
  for (int k = 0; k < 1000; ++k) {
    const Eigen::Matrix3d C = C_array_from_vessel(random_angles(rng, 180.0));
    EXPECT_TRUE((C * C.transpose()).isApprox(Eigen::Matrix3d::Identity(), kRoundOff));
    EXPECT_NEAR(C.determinant(), 1.0, kRoundOff);
  }
}

TEST(Rotations, CombinedOrderIsHeadingThenPitchThenRoll) {
  const InstallationAngles angles{0.1, -0.2, 0.3};
  const Eigen::Matrix3d expected = C_array_from_vessel_roll(0.3) * C_array_from_vessel_pitch(-0.2) *
                                   C_array_from_vessel_heading(0.1);
  EXPECT_TRUE(C_array_from_vessel(angles).isApprox(expected, kRoundOff));
}

TEST(Rotations, AnglesFromMatrixRoundTrip) {
  std::mt19937 rng(2);
  for (int k = 0; k < 1000; ++k) {
    const auto angles = random_angles(rng, 80.0);
    const auto back = installation_angles_from_matrix(C_array_from_vessel(angles));
    EXPECT_NEAR(back.heading_rad, angles.heading_rad, 1e-10);
    EXPECT_NEAR(back.pitch_rad, angles.pitch_rad, 1e-10);
    EXPECT_NEAR(back.roll_rad, angles.roll_rad, 1e-10);
  }
}

TEST(Rotations, VesselAttitudeSigns) {
  // Heading 90 deg (east): the bow (+y of B) points east (+x of G).
  const Eigen::Vector3d bow_local = C_local_from_vessel({deg_to_rad(90.0), 0.0, 0.0}) * Eigen::Vector3d::UnitY();
  EXPECT_TRUE(bow_local.isApprox(Eigen::Vector3d::UnitX(), kRoundOff)) << bow_local.transpose();
  // Pitch bow up: the bow gets a positive up component.
  const Eigen::Vector3d bow_pitched = C_local_from_vessel({0.0, deg_to_rad(10.0), 0.0}) * Eigen::Vector3d::UnitY();
  EXPECT_GT(bow_pitched.z(), 0.0) << "pitch is bow up positive";
  // Roll starboard down: the starboard axis (+x of B) gets a negative up component.
  const Eigen::Vector3d stbd = C_local_from_vessel({0.0, 0.0, deg_to_rad(10.0)}) * Eigen::Vector3d::UnitX();
  EXPECT_LT(stbd.z(), 0.0) << "roll is starboard down positive";
}

TEST(Rotations, NearestRotationReorthonormalises) {
  Eigen::Matrix3d C = C_array_from_vessel({0.3, 0.2, -0.1});
  C(0, 1) += 1e-4;
  const Eigen::Matrix3d R = nearest_rotation(C);
  EXPECT_TRUE((R * R.transpose()).isApprox(Eigen::Matrix3d::Identity(), kRoundOff));
  EXPECT_NEAR(R.determinant(), 1.0, kRoundOff);
  EXPECT_LT((R - C).norm(), 2e-4);
  // A reflection comes back as a proper rotation (determinant guard).
  const Eigen::Matrix3d reflected = Eigen::Vector3d(1, 1, -1).asDiagonal() * C_array_from_vessel({0.1, 0.1, 0.1});
  EXPECT_NEAR(nearest_rotation(reflected).determinant(), 1.0, kRoundOff);
}

TEST(Rotations, AnglesAreNormalisedIntoTheHalfOpenCircle) {
  // Exact in binary floating point: remainder() of integers of degrees is exact.
  EXPECT_EQ(normalized_angle_deg(-453.0), -93.0) << "the malformed run's roll";
  EXPECT_EQ(normalized_angle_deg(180.0), 180.0) << "the interval is (-180, 180]";
  EXPECT_EQ(normalized_angle_deg(-180.0), 180.0) << "-180 is outside (-180, 180]";
  EXPECT_EQ(normalized_angle_deg(540.0), 180.0);
  EXPECT_EQ(normalized_angle_deg(-540.0), 180.0);
  EXPECT_EQ(normalized_angle_deg(359.0), -1.0);
  EXPECT_EQ(normalized_angle_deg(0.0), 0.0);
  EXPECT_EQ(normalized_angle_deg(2.0), 2.0);
  EXPECT_NEAR(normalized_angle_rad(-std::numbers::pi), std::numbers::pi, 1e-15) << "radians: -pi maps to pi";
  EXPECT_NEAR(normalized_angle_rad(deg_to_rad(-453.0)), deg_to_rad(-93.0), 1e-14)
      << "radians agree with degrees to round-off of the 2 pi remainder";
  EXPECT_TRUE(std::isnan(normalized_angle_deg(std::nan("")))) << "NaN stays NaN";
}

TEST(Rotations, NormalisedAnglesKeepTheRotation) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> wide(-1000.0, 1000.0);
  for (int k = 0; k < 200; ++k) {
    const InstallationAngles raw{deg_to_rad(wide(rng)), deg_to_rad(wide(rng)), deg_to_rad(wide(rng))};
    const InstallationAngles n = normalized_angles(raw);
    for (double a : {n.heading_rad, n.pitch_rad, n.roll_rad}) {
      EXPECT_GT(a, -std::numbers::pi);
      EXPECT_LE(a, std::numbers::pi);
    }
    // Whole turns only: the matrices agree to round-off of angles up to ~17 rad.
    EXPECT_TRUE(C_array_from_vessel(n).isApprox(C_array_from_vessel(raw), 1e-12));
  }
}
