#include "jumptrack/core/downdate.hpp"

namespace jt::downdate {

namespace {

constexpr int kN = state::kSize;

// Column by column over the raw storage, in plain loops the compiler vectorises. Element (i, j)
// and (j, i) sum the same products in the same order, so P stays exactly symmetric.
__attribute__((always_inline)) inline void six_body(float* p, const float* u) {
  for (int j = 0; j < kN; ++j) {
    const float a0 = u[j], a1 = u[kN + j], a2 = u[2 * kN + j], a3 = u[3 * kN + j],
                a4 = u[4 * kN + j], a5 = u[5 * kN + j];
    float* col = p + j * kN;
    for (int i = 0; i < kN; ++i) {
      col[i] -= u[i] * a0 + u[kN + i] * a1 + u[2 * kN + i] * a2 + u[3 * kN + i] * a3 +
                u[4 * kN + i] * a4 + u[5 * kN + i] * a5;
    }
  }
}

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
// "avx2" alone: no FMA, so no multiply-add is contracted and the bits stay the default's.
__attribute__((target("avx2"))) void six_avx2_impl(float* p, const float* u) { six_body(p, u); }
constexpr Fn kAvx2 = &six_avx2_impl;
bool cpu_has_avx2() { return __builtin_cpu_supports("avx2") != 0; }
#else
constexpr Fn kAvx2 = nullptr;
bool cpu_has_avx2() { return false; }
#endif

}  // namespace

void six_default(float* p, const float* u) { six_body(p, u); }

const Fn six_avx2 = kAvx2;

Fn six_for_this_cpu() {
  static const Fn chosen = cpu_has_avx2() ? kAvx2 : &six_default;
  return chosen;
}

}  // namespace jt::downdate
