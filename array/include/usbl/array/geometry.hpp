#pragma once
/// \file
/// \brief Receive-array element layout in the array frame U.

#include <Eigen/Core>
#include <optional>
#include <vector>

namespace usbl::array {

/// \brief The side of a planar array's plane a transponder is taken to be on (u_z < 0 for
/// `below`, the face of an array looking down): the phases of a planar array cannot tell.
enum class HalfSpace {
  below,  ///< u_z <= 0
  above,  ///< u_z >= 0
};

/// \brief An ordered element pair (i, j), 0-based; every quantity of the pair is "i minus j":
/// `tdoa_ij_s = t_i - t_j`, `baseline_ij_array_m = p_i - p_j`.
struct ElementPair {
  int i = 0;
  int j = 0;
};

/// \brief The paper's 4-element cross: elements 1,3 on x (1 at +x), 2,4 on y (2 at +y).
/// Pairs are 0-based channel indices: `pair_13 = {0, 2}`, `pair_24 = {1, 3}` for the
/// default channel order, but any channel order whose layout is a cross is recognised.
struct CrossPairs {
  ElementPair pair_13;  ///< +x element minus -x element
  ElementPair pair_24;  ///< +y element minus -y element
  double baseline_13_m = 0.0;
  double baseline_24_m = 0.0;
};

/// \brief Positions of the receive elements in U (row k of the configuration = WAV channel k).
///
/// The constructor checks the layout: finite coordinates, no two elements closer than 1 mm,
/// not all on one line (rms extent across it at least 1 mm), and either
/// - planar: all z equal within 1 um, at least 3 elements. The phases measure u_x, u_y only;
///   u_z's sign is the configured half-space (HalfSpace), its size the unit-vector constraint;
/// - 3-D: at least 4 elements, rms depth out of their best plane at least 1 mm. The phases
///   measure all of u, so every direction of the sphere is seen without a half-space.
/// Coplanar elements in a plane that is not level (z not all equal, depth under 1 mm) are
/// refused: such an array is planar, its tilt belongs in the installation's mounting.
class ArrayGeometry {
 public:
  explicit ArrayGeometry(const Eigen::Ref<const Eigen::Matrix3Xd>& elements_array_m);

  /// \brief The 4-element cross of the paper: element spacing `spacing_m` between 1 and 3
  /// (and between 2 and 4), acoustic centre at the origin.
  [[nodiscard]] static ArrayGeometry cross(double spacing_m);

  [[nodiscard]] int element_count() const { return static_cast<int>(elements_array_m_.cols()); }
  [[nodiscard]] const Eigen::Matrix3Xd& elements_array_m() const { return elements_array_m_; }
  [[nodiscard]] Eigen::Vector3d element_array_m(int index) const { return elements_array_m_.col(index); }
  /// \brief `p_i - p_j` in U.
  [[nodiscard]] Eigen::Vector3d baseline_array_m(ElementPair pair) const;
  /// \brief Every unordered pair once, with i < j.
  [[nodiscard]] std::vector<ElementPair> all_pairs() const;
  /// \brief The cross pairs when the layout is the paper's cross (4 elements, two
  /// orthogonal baselines along x and y through the centre), otherwise empty.
  [[nodiscard]] const std::optional<CrossPairs>& cross_pairs() const { return cross_pairs_; }
  /// \brief Longest distance between two elements.
  [[nodiscard]] double max_baseline_m() const;
  /// \brief S = sum_i d_i d_i^T of the elements' x, y offsets d_i from their mean (m^2): the
  /// planar direction-cosine information is k^2 S / sigma_phi^2, so S^-1 scales every
  /// phase-limited cosine variance.
  [[nodiscard]] Eigen::Matrix2d horizontal_scatter_m2() const;
  /// \brief S3 = sum_i d_i d_i^T of the elements' offsets d_i from their mean (m^2), all three
  /// axes: the direction information of a 3-D array is k^2 S3 / sigma_phi^2.
  [[nodiscard]] Eigen::Matrix3d scatter_m2() const;
  /// \brief True when all elements share one z (the phases measure u_x, u_y only).
  [[nodiscard]] bool is_planar() const { return planar_; }

 private:
  void check_layout();

  Eigen::Matrix3Xd elements_array_m_;
  bool planar_ = true;
  std::optional<CrossPairs> cross_pairs_;
};

}  // namespace usbl::array
