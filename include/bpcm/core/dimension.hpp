#pragma once
/// \file
/// Dimension traits: the one place where 2D and 3D differ. Everything else in the library is
/// written once as a template over `dimension<D>` and asks these traits for vector types,
/// rotation state and the few formulas that change with the dimension.
///
/// Conventions (docs/conventions.md): 2D is plane strain with unit thickness, so "volume" is an
/// area per metre and a disc of radius R has volume πR². Angular quantities are scalars (about
/// +z) in 2D and 3-vectors in 3D; the rotation state is an angle in 2D and a unit quaternion in 3D.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <numbers>

namespace bpcm {

template <int D>
struct dimension {
  static_assert(D == 2 || D == 3, "bpcm: the dimension must be 2 or 3");
};

template <>
struct dimension<2> {
  static constexpr int value = 2;
  using vector = Eigen::Vector2d;
  using matrix = Eigen::Matrix2d;
  using angular = double;   ///< angular velocity / torque about +z
  using rotation = double;  ///< rotation angle about +z (radians)

  static angular zero_angular() { return 0.0; }
  static rotation identity_rotation() { return 0.0; }
  /// Torque of force `f` applied at lever arm `r` (r × f, its z component).
  static angular torque(const vector& r, const vector& f) { return r.x() * f.y() - r.y() * f.x(); }
  /// w · w (for ½ I ω²).
  static double squared_norm(angular w) { return w * w; }
  /// Velocity of a point at lever arm `r` on a body spinning at `w` (w × r).
  static vector spin_velocity(angular w, const vector& r) { return {-w * r.y(), w * r.x()}; }
  /// Advances the rotation state by angular velocity `w` over `dt`.
  static void rotate(rotation& q, angular w, double dt) { q += w * dt; }
  /// Volume of a ball of radius r: a disc of unit thickness (plane strain).
  static double ball_volume(double r) { return std::numbers::pi * r * r; }
  /// Moment of inertia factor k in I = k m r² (solid disc).
  static constexpr double inertia_factor = 0.5;
  /// Equivalent contact area of a particle of radius r on a block (Eq. 28): 2R per metre.
  static double contact_area(double r) { return 2.0 * r; }
};

template <>
struct dimension<3> {
  static constexpr int value = 3;
  using vector = Eigen::Vector3d;
  using matrix = Eigen::Matrix3d;
  using angular = Eigen::Vector3d;
  using rotation = Eigen::Quaterniond;

  static angular zero_angular() { return angular::Zero(); }
  static rotation identity_rotation() { return rotation::Identity(); }
  static angular torque(const vector& r, const vector& f) { return r.cross(f); }
  static double squared_norm(const angular& w) { return w.squaredNorm(); }
  static vector spin_velocity(const angular& w, const vector& r) { return w.cross(r); }
  /// Exact rotation by the angle |w|dt about w, applied on the left (spatial angular velocity).
  static void rotate(rotation& q, const angular& w, double dt) {
    const double angle = w.norm() * dt;
    if (angle > 0.0) q = Eigen::Quaterniond(Eigen::AngleAxisd(angle, w.normalized())) * q;
    q.normalize();
  }
  static double ball_volume(double r) { return 4.0 / 3.0 * std::numbers::pi * r * r * r; }
  /// Moment of inertia factor k in I = k m r² (solid sphere).
  static constexpr double inertia_factor = 0.4;
  /// Equivalent contact area of a particle of radius r on a block (Eq. 28): πR².
  static double contact_area(double r) { return std::numbers::pi * r * r; }
};

template <int D>
using vec = typename dimension<D>::vector;
template <int D>
using mat = typename dimension<D>::matrix;
template <int D>
using angular = typename dimension<D>::angular;
template <int D>
using rotation = typename dimension<D>::rotation;

}  // namespace bpcm
