#include <usbl/array/plane_wave.hpp>

#include <Eigen/Dense>
#include <Eigen/Eigenvalues>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace usbl::array {

double plane_wave_tdoa_s(const ArrayGeometry& geometry, ElementPair pair,
                         const Eigen::Ref<const Eigen::Vector3d>& u_array, double sound_speed_mps) {
  return -geometry.baseline_array_m(pair).dot(u_array) / sound_speed_mps;
}

double plane_wave_phase_rad(const ArrayGeometry& geometry, ElementPair pair,
                            const Eigen::Ref<const Eigen::Vector3d>& u_array, double frequency_hz,
                            double sound_speed_mps) {
  return phase_from_tdoa_rad(plane_wave_tdoa_s(geometry, pair, u_array, sound_speed_mps), frequency_hz);
}

double phase_from_tdoa_rad(double tdoa_s, double frequency_hz) {
  return -2.0 * std::numbers::pi * frequency_hz * tdoa_s;
}

double tdoa_from_phase_s(double phase_rad, double frequency_hz) {
  return -phase_rad / (2.0 * std::numbers::pi * frequency_hz);
}

double wrap_phase_rad(double phase_rad) {
  const double two_pi = 2.0 * std::numbers::pi;
  double wrapped = std::fmod(phase_rad + std::numbers::pi, two_pi);
  if (wrapped <= 0.0) wrapped += two_pi;
  return wrapped - std::numbers::pi;
}

double direction_cosine_from_phase(double phase_rad, double frequency_hz, double sound_speed_mps,
                                   double baseline_m) {
  const double wavelength_m = sound_speed_mps / frequency_hz;
  return wavelength_m * phase_rad / (2.0 * std::numbers::pi * baseline_m);
}

std::optional<Eigen::Vector3d> direction_from_cosines(double cos_x, double cos_y, double tolerance) {
  const double horizontal_sq = cos_x * cos_x + cos_y * cos_y;
  if (!std::isfinite(horizontal_sq) || horizontal_sq > 1.0 + tolerance) return std::nullopt;
  const double u_z = -std::sqrt(std::max(0.0, 1.0 - horizontal_sq));
  Eigen::Vector3d u(cos_x, cos_y, u_z);
  if (horizontal_sq > 1.0) u.head<2>() /= std::sqrt(horizontal_sq);
  return u;
}

std::optional<Eigen::Vector3d> direction_from_cosines(double cos_x, double cos_y, HalfSpace half_space,
                                                      double tolerance) {
  auto u = direction_from_cosines(cos_x, cos_y, tolerance);
  if (u && half_space == HalfSpace::above) u->z() = -u->z();
  return u;
}

double wavefront_curvature_m(const Eigen::Ref<const Eigen::Vector3d>& p_element_array_m,
                             const Eigen::Ref<const Eigen::Vector3d>& u_array, double range_m) {
  if (!(range_m > 0.0) || !std::isfinite(range_m)) {
    throw std::invalid_argument("wavefront_curvature_m: range_m must be positive and finite, got " +
                                std::to_string(range_m));
  }
  // |R u - p| - R by the difference of squares, which keeps its precision where the
  // curvature is 1e-9 of the range.
  const Eigen::Vector3d source_m = range_m * u_array;
  const double distance_m = (source_m - p_element_array_m).norm();
  const double extra_m = ((source_m - p_element_array_m).squaredNorm() - range_m * range_m) / (distance_m + range_m);
  return extra_m + p_element_array_m.dot(u_array);
}

std::optional<Eigen::Vector2d> direction_cosines_from_tdoas(const ArrayGeometry& geometry,
                                                            const std::vector<ElementPair>& pairs,
                                                            const std::vector<double>& tdoa_s,
                                                            double sound_speed_mps) {
  if (pairs.size() != tdoa_s.size()) {
    throw std::invalid_argument("direction_cosines_from_tdoas: " + std::to_string(pairs.size()) + " pairs but " +
                                std::to_string(tdoa_s.size()) + " delays");
  }
  Eigen::MatrixX2d design(static_cast<Eigen::Index>(pairs.size()), 2);
  Eigen::VectorXd path_difference_m(static_cast<Eigen::Index>(pairs.size()));
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    const auto row = static_cast<Eigen::Index>(k);
    design.row(row) = geometry.baseline_array_m(pairs[k]).head<2>().transpose();
    path_difference_m(row) = -sound_speed_mps * tdoa_s[k];
  }
  const Eigen::Matrix2d normal = design.transpose() * design;
  if (std::abs(normal.determinant()) < 1e-18) return std::nullopt;
  return Eigen::Vector2d(normal.ldlt().solve(design.transpose() * path_difference_m));
}

std::optional<Eigen::Vector3d> direction_from_tdoas(const ArrayGeometry& geometry,
                                                    const std::vector<ElementPair>& pairs,
                                                    const std::vector<double>& tdoa_s, double sound_speed_mps,
                                                    HalfSpace half_space) {
  if (geometry.is_planar()) {
    const auto cosines = direction_cosines_from_tdoas(geometry, pairs, tdoa_s, sound_speed_mps);
    if (!cosines) return std::nullopt;
    return direction_from_cosines(cosines->x(), cosines->y(), half_space);
  }
  if (pairs.size() != tdoa_s.size()) {
    throw std::invalid_argument("direction_from_tdoas: " + std::to_string(pairs.size()) + " pairs but " +
                                std::to_string(tdoa_s.size()) + " delays");
  }
  Eigen::MatrixX3d design(static_cast<Eigen::Index>(pairs.size()), 3);
  Eigen::VectorXd path_difference_m(static_cast<Eigen::Index>(pairs.size()));
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    const auto row = static_cast<Eigen::Index>(k);
    design.row(row) = geometry.baseline_array_m(pairs[k]).transpose();
    path_difference_m(row) = -sound_speed_mps * tdoa_s[k];
  }
  const Eigen::Matrix3d normal = design.transpose() * design;
  // Relative conditioning: the pairs must span all three axes.
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(normal);
  if (!(eig.eigenvalues()(0) > 1e-9 * eig.eigenvalues()(2))) return std::nullopt;
  const Eigen::Vector3d u = normal.ldlt().solve(design.transpose() * path_difference_m);
  if (!(u.norm() > 0.0) || !u.allFinite()) return std::nullopt;
  return Eigen::Vector3d(u.normalized());
}

}  // namespace usbl::array
