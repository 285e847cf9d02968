// The 25-entry state layout, defined once (docs/filter.md#state).
// Every other file indexes the state through these blocks, never through bare numbers.
#pragma once

namespace jt::state {

struct Block {
  int offset;
  int size;
  constexpr int end() const { return offset + size; }
};

constexpr Block kQuat{0, 4};         ///< q (w, x, y, z), Hamilton, rotates sensor -> global
constexpr Block kAccel{4, 3};        ///< a_g: acceleration, global frame (m/s^2)
constexpr Block kVel{7, 3};          ///< v_g: velocity, global frame (m/s)
constexpr Block kPos{10, 3};         ///< p_g: position, global frame (m)
constexpr Block kRate{13, 3};        ///< w_s: angular rate, sensor frame (rad/s)
constexpr Block kBiasAccel{16, 3};   ///< b_a: accelerometer bias (m/s^2)
constexpr Block kBiasRate{19, 3};    ///< b_w: gyroscope bias (rad/s)
constexpr Block kScaleAccel{22, 3};  ///< s_a: accelerometer sensitivity (1)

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
    "q_w",         "q_x",          "q_y",           "q_z",           "accel_x",
    "accel_y",     "accel_z",      "vel_x",         "vel_y",         "vel_z",
    "pos_x",       "pos_y",        "pos_z",         "rate_x",        "rate_y",
    "rate_z",      "bias_accel_x", "bias_accel_y",  "bias_accel_z",  "bias_rate_x",
    "bias_rate_y", "bias_rate_z",  "scale_accel_x", "scale_accel_y", "scale_accel_z"};

/// The state layout as a type, for code written once for the state and its tangent space
/// (model.hpp: F and Q by blocks). kAtt is the attitude block: the quaternion here.
struct Layout {
  static constexpr Block kAtt = kQuat;
  static constexpr Block kAccel = state::kAccel;
  static constexpr Block kVel = state::kVel;
  static constexpr Block kPos = state::kPos;
  static constexpr Block kRate = state::kRate;
  static constexpr Block kBiasAccel = state::kBiasAccel;
  static constexpr Block kBiasRate = state::kBiasRate;
  static constexpr Block kScaleAccel = state::kScaleAccel;
  static constexpr int kSize = state::kSize;
};

}  // namespace jt::state

/// The 24-entry tangent space of the smoother (docs/filter.md#the-rts-smoother): the attitude error
/// is a 3-vector (rotation vector) in place of the quaternion's 4 entries; every other block is the
/// state's, moved down by one.
namespace jt::tangent {

using state::Block;

constexpr Block after_attitude(Block b) { return {b.offset - state::kQuat.size + 3, b.size}; }

constexpr Block kAtt{0, 3};  ///< attitude error (rad), global frame
constexpr Block kAccel = after_attitude(state::kAccel);
constexpr Block kVel = after_attitude(state::kVel);
constexpr Block kPos = after_attitude(state::kPos);
constexpr Block kRate = after_attitude(state::kRate);
constexpr Block kBiasAccel = after_attitude(state::kBiasAccel);
constexpr Block kBiasRate = after_attitude(state::kBiasRate);
constexpr Block kScaleAccel = after_attitude(state::kScaleAccel);

constexpr int kSize = state::kSize - state::kQuat.size + kAtt.size;

static_assert(state::kQuat.offset == 0 && kAtt.offset == 0,
              "the attitude error replaces the quaternion at the start");
static_assert(kAccel.offset == kAtt.end() && kVel.offset == kAccel.end() &&
                  kPos.offset == kVel.end() && kRate.offset == kPos.end() &&
                  kBiasAccel.offset == kRate.end() && kBiasRate.offset == kBiasAccel.end() &&
                  kScaleAccel.offset == kBiasRate.end(),
              "tangent blocks are contiguous and in the state's order");
static_assert(kScaleAccel.end() == kSize && kSize == 24, "the tangent space has 24 entries");

/// The tangent layout as a type (see state::Layout).
struct Layout {
  static constexpr Block kAtt = tangent::kAtt;
  static constexpr Block kAccel = tangent::kAccel;
  static constexpr Block kVel = tangent::kVel;
  static constexpr Block kPos = tangent::kPos;
  static constexpr Block kRate = tangent::kRate;
  static constexpr Block kBiasAccel = tangent::kBiasAccel;
  static constexpr Block kBiasRate = tangent::kBiasRate;
  static constexpr Block kScaleAccel = tangent::kScaleAccel;
  static constexpr int kSize = tangent::kSize;
};

}  // namespace jt::tangent
