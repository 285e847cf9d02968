// The packed store of estimate and smoothed rows (format_version 4, log.estimate_detail =
// "default"; docs/recording-format.md#estimate_packed-and-smoothed_packed).
//
// One row of `estimate_packed` / `smoothed_packed` holds a block of up to kMaxSamples
// consecutive rows as little-endian BLOBs: per sample the time offset (uint32 ns from the
// block's time_ns), the flags (uint16: status, bit 15 = zero_velocity) and the fast states (q, vel,
// pos as float32); at key samples (is_key(): every kKeyStride-th, both sides of a change of the
// flags, i.e. of a rest phase, where the variances step, and the block's last) the slow values:
// the other 15 states and the 25 variances (float32), with the key samples' indices (uint16).
// Between key samples a reader interpolates the slow values linearly. The filter runs in float,
// so float32 keeps what it computed.
#pragma once

#include <cstdint>

#include "jumptrack/core/state.hpp"

namespace jt::rec::packed {

constexpr int kMaxSamples = 512;  ///< samples per block (one SQLite row, ~26 KB at default)
constexpr int kKeyStride = 64;    ///< a key sample at least every 64 samples
/// flags (uint16 per sample): bit 15 zero_velocity, bits 0-14 the status (jt::FilterStatus uses
/// bits 0-9; a status with a higher bit is refused: write it with estimate_detail full).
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

/// Whether sample i of a block of n samples with these flags must be a key sample: the first,
/// the last, every kKeyStride-th, and the samples on both sides of a change of zero_velocity (a
/// rest phase starts or ends: the variances drop or grow there within a sample). The writer adds
/// key samples between these where linear interpolation would miss a variance by more than
/// kVarianceTolerance (relative) or a bias or scale state by more than kStateTolerance σ.
constexpr double kVarianceTolerance = 0.05;
constexpr double kStateTolerance = 0.25;
inline bool is_key(int i, int n, const std::uint16_t* flags) {
  constexpr std::uint16_t kZv = kZeroVelocityBit;  // status bits (e.g. a gate) may toggle often
  return i % kKeyStride == 0 || i == n - 1 || ((flags[i] ^ flags[i - 1]) & kZv) != 0 ||
         ((flags[i + 1] ^ flags[i]) & kZv) != 0;
}

static_assert(jt::state::kQuat.offset == 0 && jt::state::kVel.offset == 7 &&
                  jt::state::kPos.offset == 10,
              "kFastStates names q, vel and pos by index: update it with the state layout");
#if defined(__BYTE_ORDER__) && __BYTE_ORDER__ != __ORDER_LITTLE_ENDIAN__
#error "the packed blobs are little-endian: add byte swapping for a big-endian target"
#endif

}  // namespace jt::rec::packed
