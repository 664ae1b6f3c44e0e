#include <usbl/array/geometry.hpp>

#include <gtest/gtest.h>

using usbl::array::ArrayGeometry;

TEST(ArrayGeometry, CrossIsRecognisedWithPairOrderPlusMinus) {
  const auto g = ArrayGeometry::cross(0.3);
  ASSERT_TRUE(g.cross_pairs());
  EXPECT_EQ(g.cross_pairs()->pair_13.i, 0);
  EXPECT_EQ(g.cross_pairs()->pair_13.j, 2);
  EXPECT_EQ(g.cross_pairs()->pair_24.i, 1);
  EXPECT_EQ(g.cross_pairs()->pair_24.j, 3);
  EXPECT_NEAR(g.cross_pairs()->baseline_13_m, 0.3, 1e-15) << "baseline is +x minus -x element";
  EXPECT_NEAR(g.max_baseline_m(), 0.3, 1e-15);
  EXPECT_EQ(g.all_pairs().size(), 6u);
}

TEST(ArrayGeometry, TriangleIsValidButNotACross) {
  Eigen::Matrix3Xd p(3, 3);
  p << 0.1, -0.05, -0.05, 0.0, 0.0866, -0.0866, 0, 0, 0;
  const ArrayGeometry g(p);
  EXPECT_FALSE(g.cross_pairs());
}

TEST(ArrayGeometry, BadLayoutsThrowWithTheValue) {
  Eigen::Matrix3Xd two(3, 2);
  two.setZero();
  two(0, 1) = 0.1;
  EXPECT_THROW(ArrayGeometry{two}, std::invalid_argument) << "fewer than 3 elements";
  Eigen::Matrix3Xd line(3, 3);
  line << 0, 0.1, 0.2, 0, 0, 0, 0, 0, 0;
  EXPECT_THROW(ArrayGeometry{line}, std::invalid_argument) << "collinear";
  Eigen::Matrix3Xd tilted(3, 3);
  tilted << 0.1, 0, -0.1, 0, 0.1, 0, 0, 0, 0.01;
  EXPECT_THROW(ArrayGeometry{tilted}, std::invalid_argument) << "not planar";
  Eigen::Matrix3Xd same(3, 3);
  same << 0.1, 0.1, -0.1, 0, 0, 0.1, 0, 0, 0;
  try {
    ArrayGeometry g(same);
    FAIL() << "coincident elements accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("elements 1 and 2"), std::string::npos) << e.what();
  }
  EXPECT_THROW((void)ArrayGeometry::cross(-0.3), std::invalid_argument);
}
