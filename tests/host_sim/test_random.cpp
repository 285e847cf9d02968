// The simulator's random numbers: pinned engine output, moments of the normal deviates,
// independent sub-streams.
#include <cmath>
#include <cstdint>

#include "jumptrack/host_sim/random.hpp"

// Last: its operator-new macros must not reach the standard headers.
#include <CppUTest/TestHarness.h>

using jt::sim::Rng;

TEST_GROUP(SimRandom){};

TEST(SimRandom, EngineIsTheStandardMt19937_64) {
  // C++ standard [rand.predef]: the 10000th output of a default-seeded mt19937_64.
  Rng rng(5489u);
  std::uint64_t x = 0;
  for (int i = 0; i < 10000; ++i) x = rng.next_u64();
  CHECK(x == 9981545732273789042ull);
}

TEST(SimRandom, UniformIsInTheHalfOpenUnitInterval) {
  Rng rng(7);
  double lo = 1.0, hi = 0.0, sum = 0.0;
  const int n = 100000;
  for (int i = 0; i < n; ++i) {
    const double u = rng.uniform();
    CHECK(u >= 0.0 && u < 1.0);
    lo = std::min(lo, u);
    hi = std::max(hi, u);
    sum += u;
  }
  CHECK(lo < 1e-3);
  CHECK(hi > 1.0 - 1e-3);
  // Mean 1/2, standard error sqrt(1/12 / n) = 9.1e-4.
  DOUBLES_EQUAL(0.5, sum / n, 5 * 9.2e-4);
}

TEST(SimRandom, NormalHasUnitMomentsAndGaussianTails) {
  Rng rng(11);
  const int n = 400000;
  double m1 = 0, m2 = 0, m4 = 0;
  int beyond2 = 0;
  for (int i = 0; i < n; ++i) {
    const double z = rng.normal();
    m1 += z;
    m2 += z * z;
    m4 += z * z * z * z;
    if (std::abs(z) > 2.0) ++beyond2;
  }
  m1 /= n;
  m2 /= n;
  m4 /= n;
  // Standard errors: mean 1/sqrt(n) = 1.6e-3, variance sqrt(2/n) = 2.2e-3,
  // fourth moment sqrt(96/n) = 0.0155; P(|z| > 2) = 0.0455, sd sqrt(p(1-p)/n) = 3.3e-4.
  DOUBLES_EQUAL(0.0, m1, 5 * 1.6e-3);
  DOUBLES_EQUAL(1.0, m2, 5 * 2.2e-3);
  DOUBLES_EQUAL(3.0, m4, 5 * 0.0155);
  DOUBLES_EQUAL(0.0455, static_cast<double>(beyond2) / n, 5 * 3.3e-4);
}

TEST(SimRandom, SameSeedSameSequenceAndStreamsDiffer) {
  Rng a(42), b(42);
  for (int i = 0; i < 1000; ++i) {
    const double x = a.normal();
    const double y = b.normal();
    CHECK(x == y);
  }
  CHECK(jt::sim::derive_seed(42, 1) != jt::sim::derive_seed(42, 2));
  CHECK(jt::sim::derive_seed(42, 1) != jt::sim::derive_seed(43, 1));
  CHECK(jt::sim::derive_seed(42, 1) == jt::sim::derive_seed(42, 1));
  // Two derived streams are uncorrelated.
  Rng s1(jt::sim::derive_seed(42, 1)), s2(jt::sim::derive_seed(42, 2));
  double c = 0;
  const int n = 100000;
  for (int i = 0; i < n; ++i) c += s1.normal() * s2.normal();
  DOUBLES_EQUAL(0.0, c / n, 5.0 / std::sqrt(static_cast<double>(n)));
}
