#pragma once
/// \file
/// \brief Far-field plane-wave model: direction <-> TDOA <-> carrier phase difference.
///
/// Signs (conventions.md): `u_array` is the unit vector in U pointing from the array
/// toward the transponder. Element i receives at `t_i = t_0 - p_i . u / c`, so
/// `tdoa_ij_s = t_i - t_j = -(p_i - p_j) . u / c` and, with `phi_i = -2*pi*f0*t_i`,
/// `phase_ij_rad = phi_i - phi_j = -2*pi*f0*tdoa_ij_s = 2*pi*(p_i - p_j) . u / lambda`.
/// For the cross (1 at +x, 3 at -x, spacing d) that is the paper's Eq. 11.

#include <usbl/array/geometry.hpp>

#include <Eigen/Core>
#include <optional>
#include <vector>

namespace usbl::array {

/// \brief `tdoa_ij_s = t_i - t_j` for a plane wave from unit direction `u_array`.
[[nodiscard]] double plane_wave_tdoa_s(const ArrayGeometry& geometry, ElementPair pair,
                                       const Eigen::Ref<const Eigen::Vector3d>& u_array, double sound_speed_mps);

/// \brief Unwrapped carrier phase difference `phi_i - phi_j` at `frequency_hz`.
[[nodiscard]] double plane_wave_phase_rad(const ArrayGeometry& geometry, ElementPair pair,
                                          const Eigen::Ref<const Eigen::Vector3d>& u_array, double frequency_hz,
                                          double sound_speed_mps);

/// \brief Phase difference (unwrapped) from a TDOA: `-2*pi*f0*tdoa`.
[[nodiscard]] double phase_from_tdoa_rad(double tdoa_s, double frequency_hz);
/// \brief TDOA from an unwrapped phase difference: `-phase/(2*pi*f0)`.
[[nodiscard]] double tdoa_from_phase_s(double phase_rad, double frequency_hz);

/// \brief Wrap a phase into (-pi, pi].
[[nodiscard]] double wrap_phase_rad(double phase_rad);

/// \brief Direction cosine along one cross baseline from its unwrapped phase difference
/// (paper Eq. 14-15): `cos = lambda * phase / (2*pi*d)` with `lambda = c/f0`.
[[nodiscard]] double direction_cosine_from_phase(double phase_rad, double frequency_hz, double sound_speed_mps,
                                                 double baseline_m);

/// \brief Unit direction from horizontal direction cosines, for a transponder below a
/// planar array: `u_z = -sqrt(1 - cos_x^2 - cos_y^2)`. Empty when `cos_x^2 + cos_y^2`
/// exceeds 1 by more than `tolerance` (no real direction); a smaller excess is clamped.
[[nodiscard]] std::optional<Eigen::Vector3d> direction_from_cosines(double cos_x, double cos_y,
                                                                    double tolerance = 1e-9);

/// \brief Unit direction from horizontal direction cosines on the side `half_space` of a
/// planar array: `u_z = -+sqrt(1 - cos_x^2 - cos_y^2)`; otherwise as above.
[[nodiscard]] std::optional<Eigen::Vector3d> direction_from_cosines(double cos_x, double cos_y, HalfSpace half_space,
                                                                    double tolerance = 1e-9);

/// \brief Extra path to element `p_element_array_m` of a spherical wavefront from a source at
/// `range_m` along unit `u_array` (from the array centre), over the plane wave's:
/// `|range u - p| - range + p . u` (m). Its even part, `(|p|^2 - (p.u)^2) / (2 range)`,
/// cancels in the difference of a symmetric pair but delays the mean arrival (1.3 mm of path,
/// 0.65 mm of Eq. 10 range, 8.7 m below the paper's cross); the odd part shrinks a pair's path difference by the
/// factor `1 - (a/range)^2 (1 - u_a^2) / 2` (a: half the baseline, u_a: the cosine along it),
/// -1e-4 of the cosine at 10 m for a = 0.15 m. Subtract it from the element's path before a
/// plane-wave solve.
[[nodiscard]] double wavefront_curvature_m(const Eigen::Ref<const Eigen::Vector3d>& p_element_array_m,
                                           const Eigen::Ref<const Eigen::Vector3d>& u_array, double range_m);

/// \brief Least-squares horizontal direction cosines from path differences over any set
/// of pairs of a planar array: solves `(p_i - p_j)_xy . u_xy = -c * tdoa_ij` for u_xy.
/// `tdoa_s[k]` belongs to `pairs[k]`. Empty when the pairs do not span the plane.
[[nodiscard]] std::optional<Eigen::Vector2d> direction_cosines_from_tdoas(const ArrayGeometry& geometry,
                                                                          const std::vector<ElementPair>& pairs,
                                                                          const std::vector<double>& tdoa_s,
                                                                          double sound_speed_mps);

/// \brief Least-squares unit direction from the delays of any set of pairs of any array:
/// for a 3-D array `(p_i - p_j) . u = -c * tdoa_ij` is solved for all of u and the result
/// normalised; for a planar one for u_xy, with u_z's sign from `half_space`. Empty when the
/// pairs do not span the array's directions or give no real direction.
[[nodiscard]] std::optional<Eigen::Vector3d> direction_from_tdoas(const ArrayGeometry& geometry,
                                                                  const std::vector<ElementPair>& pairs,
                                                                  const std::vector<double>& tdoa_s,
                                                                  double sound_speed_mps,
                                                                  HalfSpace half_space = HalfSpace::below);

}  // namespace usbl::array
