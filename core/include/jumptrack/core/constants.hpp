// The physical and mathematical constants of every library, tool and test: one definition each
// (issue 13). The float variants are the same literals in float for the float per-sample code
// (e.g. the HAL's LSB scaling), so a value is bit-identical to the one it replaced.
#pragma once

namespace jt {

/// pi (the literal of M_PI, which is not standard C++).
inline constexpr double kPi = 3.14159265358979323846;
/// Standard gravity g_n (m/s^2), also the unit "g" of the datasheets and of imported files.
inline constexpr double kStandardGravity_mps2 = 9.80665;
inline constexpr double kDegToRad = kPi / 180.0;
inline constexpr double kRadToDeg = 180.0 / kPi;

inline constexpr float kPiF = 3.14159265358979323846f;
inline constexpr float kStandardGravityF_mps2 = 9.80665f;
inline constexpr float kDegToRadF = kPiF / 180.0f;
inline constexpr float kRadToDegF = 180.0f / kPiF;

}  // namespace jt
