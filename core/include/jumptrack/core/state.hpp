// The 25-entry state layout, defined once (../shared/notes/seed-errata.md, "State layout").
// Every other file indexes the state through these blocks, never through bare numbers.
#pragma once

namespace jt::state {

struct Block {
  int offset;
  int size;
  constexpr int end() const { return offset + size; }
};

constexpr Block kQuat{0, 4};        ///< q (w, x, y, z), Hamilton, rotates sensor -> global
constexpr Block kAccel{4, 3};       ///< a_g: acceleration, global frame (m/s^2)
constexpr Block kVel{7, 3};         ///< v_g: velocity, global frame (m/s)
constexpr Block kPos{10, 3};        ///< p_g: position, global frame (m)
constexpr Block kRate{13, 3};       ///< w_s: angular rate, sensor frame (rad/s)
constexpr Block kBiasAccel{16, 3};  ///< b_a: accelerometer bias (m/s^2)
constexpr Block kBiasRate{19, 3};   ///< b_w: gyroscope bias (rad/s)
constexpr Block kScaleAccel{22, 3}; ///< s_a: accelerometer sensitivity (1)

constexpr int kSize = 25;

static_assert(kQuat.offset == 0, "layout starts at 0");
static_assert(kAccel.offset == kQuat.end() && kVel.offset == kAccel.end() &&
                  kPos.offset == kVel.end() && kRate.offset == kPos.end() &&
                  kBiasAccel.offset == kRate.end() && kBiasRate.offset == kBiasAccel.end() &&
                  kScaleAccel.offset == kBiasRate.end(),
              "blocks are contiguous and in the seed's order");
static_assert(kScaleAccel.end() == kSize && kSize == 25, "the state has 25 entries");

/// Names for logs and recordings, one per state index.
constexpr const char* kNames[kSize] = {
    "q_w",      "q_x",      "q_y",      "q_z",      "accel_x",  "accel_y",  "accel_z",
    "vel_x",    "vel_y",    "vel_z",    "pos_x",    "pos_y",    "pos_z",    "rate_x",
    "rate_y",   "rate_z",   "bias_accel_x", "bias_accel_y", "bias_accel_z", "bias_rate_x",
    "bias_rate_y", "bias_rate_z", "scale_accel_x", "scale_accel_y", "scale_accel_z"};

}  // namespace jt::state
