// The packed store of estimate and smoothed rows (format_version 4, log.estimate_detail =
// "default"; docs/recording-format.md#estimate_packed-and-smoothed_packed).
//
// One row of `estimate_packed` / `smoothed_packed` holds a block of up to kMaxSamples
// consecutive rows as little-endian BLOBs: per sample the time offset (uint32 ns from the
// block's time_ns), the flags (uint16: status, bit 15 = zero_velocity) and the fast states (q, vel,
// pos as float32); at key samples (every kKeyStride-th and the last of the block) the slow values:
// the other 15 states and the 25 variances (float32). Between key samples a reader interpolates
// the slow values linearly. The filter runs in float, so float32 keeps what it computed.
#pragma once

#include <cstdint>

#include "jumptrack/core/state.hpp"

namespace jt::rec::packed {

constexpr int kMaxSamples = 512;  ///< samples per block (one SQLite row, ~26 KB at default)
constexpr int kKeyStride = 64;    ///< a key sample every 64 samples, and the block's last
/// flags (uint16 per sample): bit 15 zero_velocity, bits 0-14 the status (jt::FilterStatus uses
/// bits 0-7; a status with a higher bit is refused: write it with estimate_detail full).
constexpr std::uint16_t kZeroVelocityBit = 1u << 15;
constexpr std::uint32_t kStatusMask = kZeroVelocityBit - 1u;

/// State indices stored for every sample, in blob order: q_w..q_z, vel_x..z, pos_x..z.
constexpr int kFastStates[] = {0, 1, 2, 3, 7, 8, 9, 10, 11, 12};
constexpr int kFastCount = static_cast<int>(sizeof kFastStates / sizeof kFastStates[0]);
/// Slow values per key sample: the states not in kFastStates (ascending), then var[0..24].
constexpr int kSlowStateCount = jt::state::kSize - kFastCount;
constexpr int kSlowCount = kSlowStateCount + jt::state::kSize;

constexpr bool is_fast(int state_index) {
  for (int i : kFastStates) {
    if (i == state_index) return true;
  }
  return false;
}

/// Whether sample i of a block of n samples is a key sample.
constexpr bool is_key(int i, int n) { return i % kKeyStride == 0 || i == n - 1; }
/// Key samples in a block of n samples.
constexpr int key_count(int n) {
  return n <= 0 ? 0 : (n - 1) / kKeyStride + 1 + ((n - 1) % kKeyStride != 0 ? 1 : 0);
}

static_assert(jt::state::kQuat.offset == 0 && jt::state::kVel.offset == 7 &&
                  jt::state::kPos.offset == 10,
              "kFastStates names q, vel and pos by index: update it with the state layout");
#if defined(__BYTE_ORDER__) && __BYTE_ORDER__ != __ORDER_LITTLE_ENDIAN__
#error "the packed blobs are little-endian: add byte swapping for a big-endian target"
#endif

}  // namespace jt::rec::packed
