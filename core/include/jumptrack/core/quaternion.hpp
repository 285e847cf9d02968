// Quaternion helpers. Convention (docs/filter.md#corrections-to-the-seed): Hamilton, scalar first,
// q = (w, x, y, z) rotates sensor-frame vectors into the global frame:
//   v_global = q (x) v_sensor (x) q*.
// Stored as a plain 4-vector so the storage order is never ambiguous (Eigen::Quaternion
// stores x, y, z, w).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>  // cross()
#include <cmath>

namespace jt {

template <typename T>
using Vec3 = Eigen::Matrix<T, 3, 1>;
template <typename T>
using Vec4 = Eigen::Matrix<T, 4, 1>;
template <typename T>
using Mat3 = Eigen::Matrix<T, 3, 3>;
template <typename T>
using Mat4 = Eigen::Matrix<T, 4, 4>;
template <typename T>
using Mat43 = Eigen::Matrix<T, 4, 3>;

template <typename T>
Vec4<T> quat_identity() {
  return Vec4<T>(T(1), T(0), T(0), T(0));
}

/// Hamilton product a (x) b.
template <typename T>
Vec4<T> quat_multiply(const Vec4<T>& a, const Vec4<T>& b) {
  return Vec4<T>(a(0) * b(0) - a(1) * b(1) - a(2) * b(2) - a(3) * b(3),
                 a(0) * b(1) + a(1) * b(0) + a(2) * b(3) - a(3) * b(2),
                 a(0) * b(2) - a(1) * b(3) + a(2) * b(0) + a(3) * b(1),
                 a(0) * b(3) + a(1) * b(2) - a(2) * b(1) + a(3) * b(0));
}

template <typename T>
Vec4<T> quat_conjugate(const Vec4<T>& q) {
  return Vec4<T>(q(0), -q(1), -q(2), -q(3));
}

/// [v]x : the matrix with skew(v) u = v x u.
template <typename T>
Mat3<T> skew(const Vec3<T>& v) {
  Mat3<T> m;
  m << T(0), -v(2), v(1), v(2), T(0), -v(0), -v(1), v(0), T(0);
  return m;
}

/// Xi(q): q (x) [0, w] = Xi(q) w  (4x3).
template <typename T>
Mat43<T> quat_xi(const Vec4<T>& q) {
  Mat43<T> m;
  m << -q(1), -q(2), -q(3),  //
      q(0), -q(3), q(2),     //
      q(3), q(0), -q(1),     //
      -q(2), q(1), q(0);
  return m;
}

/// Omega(w) of the seed: Omega(w) q = q (x) [0, w] (integrates a sensor-frame rate).
template <typename T>
Mat4<T> omega_matrix(const Vec3<T>& w) {
  Mat4<T> m;
  m << T(0), -w(0), -w(1), -w(2),  //
      w(0), T(0), w(2), -w(1),     //
      w(1), -w(2), T(0), w(0),     //
      w(2), w(1), -w(0), T(0);
  return m;
}

/// Rotation matrix of q (sensor -> global) for unit q; quadratic in q as written.
template <typename T>
Mat3<T> rotation_sensor_to_global(const Vec4<T>& q) {
  const T w = q(0), x = q(1), y = q(2), z = q(3);
  Mat3<T> r;
  r << w * w + x * x - y * y - z * z, T(2) * (x * y - w * z), T(2) * (x * z + w * y),  //
      T(2) * (x * y + w * z), w * w - x * x + y * y - z * z, T(2) * (y * z - w * x),   //
      T(2) * (x * z - w * y), T(2) * (y * z + w * x), w * w - x * x - y * y + z * z;
  return r;
}

/// The seed's R_q(q) (Diebel 2006): global -> sensor, the transpose of the matrix above.
template <typename T>
Mat3<T> rotation_global_to_sensor(const Vec4<T>& q) {
  return rotation_sensor_to_global(q).transpose();
}

/// sin(x)/x, with its Taylor series near 0 where the quotient loses precision.
template <typename T>
T sinc(T x) {
  const T x2 = x * x;
  if (std::abs(x) < T(1e-2)) return T(1) - x2 / T(6) * (T(1) - x2 / T(20) * (T(1) - x2 / T(42)));
  return std::sin(x) / x;
}

/// exp of a rotation vector: the unit quaternion rotating by |rotvec| about rotvec.
template <typename T>
Vec4<T> quat_from_rotvec(const Vec3<T>& rotvec) {
  const T half = T(0.5) * rotvec.norm();
  Vec4<T> q;
  q(0) = std::cos(half);
  q.template tail<3>() = T(0.5) * sinc(half) * rotvec;
  return q;
}

/// Rotation vector of a unit quaternion (angle in [0, pi]).
template <typename T>
Vec3<T> quat_to_rotvec(const Vec4<T>& q_in) {
  Vec4<T> q = q_in.normalized();
  if (q(0) < T(0)) q = -q;
  const T vn = q.template tail<3>().norm();
  const T angle = T(2) * std::atan2(vn, q(0));
  if (vn < T(1e-12)) return T(2) * q.template tail<3>();
  return (angle / vn) * q.template tail<3>();
}

/// Angle (rad) of the rotation between two attitudes.
template <typename T>
T quat_angle_between(const Vec4<T>& a, const Vec4<T>& b) {
  const T d = std::abs(a.normalized().dot(b.normalized()));
  return T(2) * std::acos(std::min(T(1), d));
}

/// q from yaw-pitch-roll (z-y'-x'', radians): q = qz(yaw) (x) qy(pitch) (x) qx(roll).
template <typename T>
Vec4<T> quat_from_euler_zyx(T yaw, T pitch, T roll) {
  const Vec4<T> qz(std::cos(yaw / 2), T(0), T(0), std::sin(yaw / 2));
  const Vec4<T> qy(std::cos(pitch / 2), T(0), std::sin(pitch / 2), T(0));
  const Vec4<T> qx(std::cos(roll / 2), std::sin(roll / 2), T(0), T(0));
  return quat_multiply(quat_multiply(qz, qy), qx);
}

/// (yaw, pitch, roll) in radians, z-y'-x'' (for reading and plots).
template <typename T>
Vec3<T> quat_to_euler_zyx(const Vec4<T>& q_in) {
  const Vec4<T> q = q_in.normalized();
  const T w = q(0), x = q(1), y = q(2), z = q(3);
  const T yaw = std::atan2(T(2) * (w * z + x * y), T(1) - T(2) * (y * y + z * z));
  const T s = std::max(T(-1), std::min(T(1), T(2) * (w * y - z * x)));
  const T pitch = std::asin(s);
  const T roll = std::atan2(T(2) * (w * x + y * z), T(1) - T(2) * (x * x + y * y));
  return Vec3<T>(yaw, pitch, roll);
}

}  // namespace jt
