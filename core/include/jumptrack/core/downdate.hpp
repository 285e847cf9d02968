// The symmetric rank-6 downdate P -= U U^T of the filter's update (ekf.cpp, fuse_rows): about
// half of an IMU step (docs/performance.md). On x86-64 it is compiled twice, for SSE2 (every
// x86-64) and for AVX2, and the filter picks the copy the CPU runs. AVX2 without FMA does the
// same multiplications and additions in the same order per element: both give the same bits
// (tests/core/test_downdate.cpp).
#pragma once

#include "jumptrack/core/state.hpp"

namespace jt::downdate {

/// P (kSize x kSize, column-major) -= U U^T, U six columns of kSize (column-major).
using Fn = void (*)(float* P, const float* U);

/// The portable copy (the compiler's default vector width).
void six_default(float* P, const float* U);
/// The AVX2 copy; nullptr where it is not compiled (not x86-64).
extern const Fn six_avx2;
/// The fastest copy this CPU runs (decided once, at the first call).
Fn six_for_this_cpu();

}  // namespace jt::downdate
