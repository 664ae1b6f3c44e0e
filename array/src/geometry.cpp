#include <usbl/array/geometry.hpp>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace usbl::array {
namespace {

constexpr double kMinElementSeparation_m = 1e-3;
constexpr double kPlanarTolerance_m = 1e-6;
// A 3-D array's elements must leave their best plane by at least this much (rms), as two
// elements must be this far apart: a smaller depth cannot tell the two half-spaces apart.
constexpr double kMinDepth_m = 1e-3;

std::string format_element(const Eigen::Vector3d& p) {
  std::ostringstream out;
  out << "[" << p.x() << ", " << p.y() << ", " << p.z() << "]";
  return out.str();
}

// A cross needs elements on +x, -x, +y, -y, symmetric about the centre.
std::optional<CrossPairs> find_cross(const Eigen::Matrix3Xd& p) {
  if (p.cols() != 4) return std::nullopt;
  constexpr double tol_m = 1e-6;
  int plus_x = -1, minus_x = -1, plus_y = -1, minus_y = -1;
  for (int k = 0; k < 4; ++k) {
    const Eigen::Vector3d e = p.col(k);
    if (std::abs(e.y()) < tol_m && e.x() > tol_m) plus_x = k;
    if (std::abs(e.y()) < tol_m && e.x() < -tol_m) minus_x = k;
    if (std::abs(e.x()) < tol_m && e.y() > tol_m) plus_y = k;
    if (std::abs(e.x()) < tol_m && e.y() < -tol_m) minus_y = k;
  }
  if (plus_x < 0 || minus_x < 0 || plus_y < 0 || minus_y < 0) return std::nullopt;
  CrossPairs pairs;
  pairs.pair_13 = {plus_x, minus_x};
  pairs.pair_24 = {plus_y, minus_y};
  pairs.baseline_13_m = p(0, plus_x) - p(0, minus_x);
  pairs.baseline_24_m = p(1, plus_y) - p(1, minus_y);
  return pairs;
}

}  // namespace

ArrayGeometry::ArrayGeometry(const Eigen::Ref<const Eigen::Matrix3Xd>& elements_array_m)
    : elements_array_m_(elements_array_m) {
  const auto n = elements_array_m_.cols();
  if (n < 3) {
    throw std::invalid_argument("array needs at least 3 elements (4 for a 3-D layout), got " + std::to_string(n));
  }
  if (!elements_array_m_.allFinite()) {
    throw std::invalid_argument("array element positions must be finite numbers");
  }
  for (Eigen::Index i = 0; i < n; ++i) {
    for (Eigen::Index j = i + 1; j < n; ++j) {
      const double separation_m = (elements_array_m_.col(i) - elements_array_m_.col(j)).norm();
      if (separation_m < kMinElementSeparation_m) {
        throw std::invalid_argument("array elements " + std::to_string(i + 1) + " and " + std::to_string(j + 1) +
                                    " are " + std::to_string(separation_m) +
                                    " m apart (at least 0.001 m needed): " +
                                    format_element(elements_array_m_.col(i)));
      }
    }
  }
  check_layout();
  cross_pairs_ = find_cross(elements_array_m_);
}

void ArrayGeometry::check_layout() {
  const auto n = elements_array_m_.cols();
  // Rms extents of the layout along its principal axes (ascending).
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(scatter_m2());
  const Eigen::Vector3d extent_m = (eig.eigenvalues().cwiseMax(0.0) / static_cast<double>(n)).cwiseSqrt();
  if (extent_m(1) < kMinElementSeparation_m) {
    throw std::invalid_argument("array elements are collinear (rms extent across the line " +
                                std::to_string(extent_m(1)) +
                                " m, at least 0.001 m needed): the direction cannot be measured");
  }
  const double z0_m = elements_array_m_(2, 0);
  double z_spread_m = 0.0;
  for (Eigen::Index i = 1; i < n; ++i) z_spread_m = std::max(z_spread_m, std::abs(elements_array_m_(2, i) - z0_m));
  if (z_spread_m <= kPlanarTolerance_m) {
    planar_ = true;
    return;
  }
  if (extent_m(0) < kMinDepth_m) {
    const Eigen::Vector3d normal = eig.eigenvectors().col(0);
    throw std::invalid_argument(
        "array elements lie in one plane that is not level (normal " + format_element(normal) + ", z differ by " +
        std::to_string(z_spread_m) + " m, rms depth out of the plane " + std::to_string(extent_m(0)) +
        " m): give a planar array equal z (tilt it with installation.mounting), or a 3-D array at least 0.001 m "
        "of depth");
  }
  planar_ = false;  // three points always share a plane: a 3-D layout here has 4 or more
}

ArrayGeometry ArrayGeometry::cross(double spacing_m) {
  if (!(spacing_m > 0.0) || !std::isfinite(spacing_m)) {
    throw std::invalid_argument("cross array spacing must be positive, got " + std::to_string(spacing_m) + " m");
  }
  const double r_m = 0.5 * spacing_m;
  Eigen::Matrix3Xd p(3, 4);
  p.col(0) << r_m, 0.0, 0.0;
  p.col(1) << 0.0, r_m, 0.0;
  p.col(2) << -r_m, 0.0, 0.0;
  p.col(3) << 0.0, -r_m, 0.0;
  return ArrayGeometry(p);
}

Eigen::Vector3d ArrayGeometry::baseline_array_m(ElementPair pair) const {
  return elements_array_m_.col(pair.i) - elements_array_m_.col(pair.j);
}

std::vector<ElementPair> ArrayGeometry::all_pairs() const {
  std::vector<ElementPair> pairs;
  for (int i = 0; i < element_count(); ++i) {
    for (int j = i + 1; j < element_count(); ++j) pairs.push_back({i, j});
  }
  return pairs;
}

double ArrayGeometry::max_baseline_m() const {
  double longest_m = 0.0;
  for (const auto& pair : all_pairs()) longest_m = std::max(longest_m, baseline_array_m(pair).norm());
  return longest_m;
}

Eigen::Matrix3d ArrayGeometry::scatter_m2() const {
  const Eigen::Vector3d mean_m = elements_array_m_.rowwise().mean();
  const Eigen::Matrix3Xd d_m = elements_array_m_.colwise() - mean_m;
  return d_m * d_m.transpose();
}

Eigen::Matrix2d ArrayGeometry::horizontal_scatter_m2() const {
  const Eigen::Vector2d mean_xy_m = elements_array_m_.topRows<2>().rowwise().mean();
  Eigen::Matrix2d scatter_m2 = Eigen::Matrix2d::Zero();
  for (Eigen::Index i = 0; i < elements_array_m_.cols(); ++i) {
    const Eigen::Vector2d d_m = elements_array_m_.col(i).head<2>() - mean_xy_m;
    scatter_m2 += d_m * d_m.transpose();
  }
  return scatter_m2;
}

}  // namespace usbl::array
