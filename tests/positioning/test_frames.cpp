#include <usbl/positioning/frames.hpp>

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include <random>

using namespace usbl::positioning;
using namespace usbl::core;

TEST(Frames, ArrayVesselLocalRoundTripOverManySamples) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> angle(-3.1, 3.1), small(-0.5, 0.5), pos(-2000.0, 2000.0);
  for (int k = 0; k < 1000; ++k) {
    Installation inst{{small(rng), small(rng), small(rng)}, {small(rng) * 10, small(rng) * 10, small(rng) * 10}};
    VesselPose pose{{pos(rng), pos(rng), small(rng)}, {angle(rng), small(rng), small(rng)}};
    const Eigen::Vector3d p_array_m(pos(rng) * 0.5, pos(rng) * 0.5, -std::abs(pos(rng)));
    const Eigen::Vector3d p_local_m = p_local_from_array(pose, inst, p_array_m);
    const Eigen::Vector3d back_m = p_array_from_local(pose, inst, p_local_m);
    // Round-off grows with the coordinates: 1e-12 relative to a few km.
    EXPECT_LT((back_m - p_array_m).norm(), 1e-9) << "U -> B -> G -> B -> U must return the point";
  }
}

TEST(Frames, LeverArmIsTheArrayCentreInVesselFrame) {
  Installation inst;
  inst.lever_arm_vessel_m = {1.0, 2.0, -3.0};
  EXPECT_TRUE(p_vessel_from_array(inst, Eigen::Vector3d::Zero()).isApprox(inst.lever_arm_vessel_m));
  EXPECT_TRUE(p_array_from_vessel(inst, inst.lever_arm_vessel_m).isZero(1e-15));
}

TEST(Frames, HomogeneousTransformsOfEq38And39AreInverse) {
  const double L = 1000.0, theta = 0.7;
  const Eigen::Matrix4d T_vb = T_vessel_from_aux(L, theta);
  const Eigen::Matrix4d T_av = T_aux_from_vessel(L, theta);
  EXPECT_TRUE((T_vb * T_av).isApprox(Eigen::Matrix4d::Identity(), 1e-12));
  // Eq. 38: P_T^A = (0, 0, -h) maps to P_T^B = (L, 0, -h).
  const Eigen::Vector4d p_aux(0, 0, -100.0, 1.0);
  EXPECT_TRUE((T_vb * p_aux).isApprox(Eigen::Vector4d(L, 0, -100.0, 1.0), 1e-12));
  // Eq. 39 entries: [c, s, 0, -L c; -s, c, 0, L s].
  EXPECT_NEAR(T_av(0, 3), -L * std::cos(theta), 1e-9);
  EXPECT_NEAR(T_av(1, 3), L * std::sin(theta), 1e-9);
}

TEST(Frames, MountingPresetsPointTheArrayFaceWhereTheirNamesSay) {
  // The array faces its -z axis; C_U^B * (0, 0, -1) is that face in the vessel frame.
  const auto face_in_vessel = [](const char* preset) {
    Mounting m;
    m.nominal = *mounting_preset(preset);
    return Eigen::Vector3d(C_array_from_vessel_nominal(m).transpose() * Eigen::Vector3d(0.0, 0.0, -1.0));
  };
  constexpr double kTol = 1e-15;  // sines and cosines of multiples of 90 deg
  EXPECT_TRUE(face_in_vessel("standard").isApprox(Eigen::Vector3d(0, 0, -1), kTol)) << "looking down";
  EXPECT_TRUE(face_in_vessel("upside_down").isApprox(Eigen::Vector3d(0, 0, 1), kTol)) << "looking up";
  EXPECT_TRUE(face_in_vessel("sideways_starboard").isApprox(Eigen::Vector3d(1, 0, 0), kTol)) << "to starboard (+x)";
  EXPECT_TRUE(face_in_vessel("sideways_port").isApprox(Eigen::Vector3d(-1, 0, 0), kTol)) << "to port (-x)";
  EXPECT_FALSE(mounting_preset("upsidedown")) << "unknown names are not guessed";
}

TEST(Frames, HalfSpaceIsImpliedByTheMountingUnlessConfigured) {
  Mounting m;
  EXPECT_EQ(target_half_space(m), TargetHalfSpace::negative_z);
  m.nominal = *mounting_preset("upside_down");
  EXPECT_EQ(target_half_space(m), TargetHalfSpace::positive_z) << "targets below the vessel are above the array plane";
  m.nominal = *mounting_preset("sideways_starboard");
  EXPECT_EQ(target_half_space(m), TargetHalfSpace::negative_z) << "sideways: the side the array faces";
  m.half_space = TargetHalfSpace::positive_z;
  EXPECT_EQ(target_half_space(m), TargetHalfSpace::positive_z) << "the explicit override wins";
}

TEST(Frames, MisalignmentIsAboutTheVesselAxesForEveryMounting) {
  // C_B^U = C(nominal) C(misalignment): the misalignment alone turns vessel vectors before the
  // nominal mounting, so undoing the nominal leaves the standard mounting's relation.
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> small(-0.05, 0.05), pos(-100.0, 100.0);
  for (const char* preset : {"standard", "upside_down", "sideways_starboard", "sideways_port"}) {
    Installation inst{{small(rng), small(rng), small(rng)}, {1.0, -2.0, 0.5}};
    inst.mounting.nominal = *mounting_preset(preset);
    Installation plain = inst;
    plain.mounting = Mounting{};
    const Eigen::Vector3d p_vessel_m(pos(rng), pos(rng), -std::abs(pos(rng)));
    const Eigen::Vector3d mounted = p_array_from_vessel(inst, p_vessel_m);
    EXPECT_TRUE((C_array_from_vessel_nominal(inst.mounting).transpose() * mounted)
                    .isApprox(p_array_from_vessel(plain, p_vessel_m), 1e-12))
        << preset;
    EXPECT_TRUE(p_vessel_from_array(inst, mounted).isApprox(p_vessel_m, 1e-12)) << preset << ": round trip";
  }
}
