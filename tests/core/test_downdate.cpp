// The rank-6 downdate's copies (core/src/downdate.cpp): the portable one against the same
// update in double, and the AVX2 one bit for bit against the portable one.
#include <CppUTest/TestHarness.h>

#include <cmath>
#include <cstring>
#include <random>

#include "jumptrack/core/downdate.hpp"

namespace {

constexpr int kN = jt::state::kSize;

struct Inputs {
  float P[kN * kN];
  float U[6 * kN];
};

// A symmetric P and six columns of U from one seed; U's magnitudes spread over decades like a
// filter's (variances from 1e-8 to 1e2).
Inputs random_inputs(unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> unit(-1.0f, 1.0f);
  Inputs in{};
  for (int j = 0; j < kN; ++j)
    for (int i = 0; i <= j; ++i)
      in.P[j * kN + i] = in.P[i * kN + j] = unit(rng) * std::pow(10.0f, float(i % 5 - 2));
  for (int k = 0; k < 6 * kN; ++k) in.U[k] = unit(rng) * std::pow(10.0f, float(k % 7 - 4));
  return in;
}

}  // namespace

TEST_GROUP(Downdate){};

TEST(Downdate, PortableCopyIsTheDoubleUpdateWithinFloatRounding) {
  for (unsigned seed = 1; seed <= 20; ++seed) {
    Inputs in = random_inputs(seed);
    double expected[kN * kN];
    double scale[kN * kN];
    for (int j = 0; j < kN; ++j)
      for (int i = 0; i < kN; ++i) {
        double sum = 0.0, mag = std::abs(double(in.P[j * kN + i]));
        for (int m = 0; m < 6; ++m) {
          const double t = double(in.U[m * kN + i]) * double(in.U[m * kN + j]);
          sum += t;
          mag += std::abs(t);
        }
        expected[j * kN + i] = double(in.P[j * kN + i]) - sum;
        scale[j * kN + i] = mag;
      }
    jt::downdate::six_default(in.P, in.U);
    for (int k = 0; k < kN * kN; ++k) {
      // float rounding of 13 operations on terms of magnitude `scale`
      DOUBLES_EQUAL(expected[k], double(in.P[k]), 16.0 * 6e-8 * scale[k] + 1e-30);
    }
    for (int j = 0; j < kN; ++j)
      for (int i = 0; i < kN; ++i)
        CHECK_EQUAL_TEXT(0, std::memcmp(&in.P[j * kN + i], &in.P[i * kN + j], sizeof(float)),
                         "P stays exactly symmetric");
  }
}

TEST(Downdate, Avx2CopyGivesTheBitsOfThePortableOne) {
  if (jt::downdate::six_avx2 == nullptr ||
      jt::downdate::six_for_this_cpu() != jt::downdate::six_avx2) {
    UT_PRINT("Downdate: no AVX2 copy on this CPU or build; compared the chosen copy only");
    CHECK(jt::downdate::six_for_this_cpu() == &jt::downdate::six_default);
    return;
  }
  for (unsigned seed = 1; seed <= 50; ++seed) {
    Inputs a = random_inputs(seed);
    Inputs b = a;
    jt::downdate::six_default(a.P, a.U);
    jt::downdate::six_avx2(b.P, b.U);
    CHECK_EQUAL(0, std::memcmp(a.P, b.P, sizeof(a.P)));
  }
}
