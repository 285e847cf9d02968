// Helpers shared by the host_sim tests: run a simulation that must succeed, read vectors out
// of truth samples, find contiguous runs of samples.
#pragma once

#include <cmath>
#include <cstddef>
#include <string>
#include <utility>
#include <vector>

#include "jumptrack/core/quaternion.hpp"
#include "jumptrack/host_sim/simulator.hpp"
#include "jumptrack/core/constants.hpp"

// Last: its operator-new macros must not reach the standard headers.
#include <CppUTest/TestHarness.h>

namespace jt::sim::test {

inline SimResult run_ok(const SimOptions& options) {
  Result<SimResult> r = simulate(options);
  CHECK_TEXT(r.ok(), r.message().c_str());
  return std::move(r.value());
}

inline Vec3d pos(const jt::TruthSample& t) {
  return Vec3d(t.pos_global_m[0], t.pos_global_m[1], t.pos_global_m[2]);
}
inline Vec3d vel(const jt::TruthSample& t) {
  return Vec3d(t.vel_global_mps[0], t.vel_global_mps[1], t.vel_global_mps[2]);
}
inline Vec3d acc(const jt::TruthSample& t) {
  return Vec3d(t.accel_global_mps2[0], t.accel_global_mps2[1], t.accel_global_mps2[2]);
}
inline Vec3d rate(const jt::TruthSample& t) {
  return Vec3d(t.rate_sensor_radps[0], t.rate_sensor_radps[1], t.rate_sensor_radps[2]);
}
inline Vec4d quat(const jt::TruthSample& t) {
  return Vec4d(t.quat[0], t.quat[1], t.quat[2], t.quat[3]);
}

/// The global "up" direction seen in the sensor frame.
inline Vec3d up_in_sensor(const Vec4d& q) {
  return jt::rotation_sensor_to_global(q).transpose() * Vec3d(0.0, 0.0, 1.0);
}

/// "+x", "-y", ... : the sensor axis within 1 degree of up, or "" when none is.
inline std::string axis_up(const Vec4d& q) {
  const Vec3d u = up_in_sensor(q);
  for (int i = 0; i < 3; ++i) {
    if (std::abs(u(i)) > std::cos(1.0 * kDegToRad)) {
      return std::string(u(i) > 0 ? "+" : "-") + "xyz"[i];
    }
  }
  return "";
}

/// Index ranges [first, last] of contiguous samples where pred(i) holds.
template <class Pred>
std::vector<std::pair<std::size_t, std::size_t>> runs(std::size_t n, Pred pred) {
  std::vector<std::pair<std::size_t, std::size_t>> out;
  std::size_t i = 0;
  while (i < n) {
    if (!pred(i)) {
      ++i;
      continue;
    }
    std::size_t j = i;
    while (j + 1 < n && pred(j + 1)) ++j;
    out.emplace_back(i, j);
    i = j + 1;
  }
  return out;
}

}  // namespace jt::sim::test
