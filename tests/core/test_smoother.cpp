// The RTS smoother against a double reference smoother on the same history, and against
// the truth of a synthetic motion.
#include <Eigen/SVD>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "jumptrack/core/ekf.hpp"
#include "jumptrack/core/model.hpp"
#include "jumptrack/core/smoother.hpp"
#include "jumptrack/core/constants.hpp"
#include "synthetic_motion.hpp"

#include <CppUTest/TestHarness.h>
#include <CppUTest/TestMemoryAllocator.h>

using namespace jt;
using namespace jt::state;

namespace {

FilterParams calibrated_params(const test::MotionOptions& o) {
  FilterParams p;
  InitialState& init = p.initial;
  for (int i = 0; i < 3; ++i) {
    init.bias_accel_mps2.value[i] = o.bias_accel_mps2(i);
    init.bias_rate_radps.value[i] = o.bias_rate_radps(i);
  }
  for (InitialBlock<3>* b : {&init.bias_accel_mps2, &init.bias_rate_radps, &init.scale_accel})
    for (double& s : b->sigma) s *= 0.01;
  return p;
}

// Plain double RTS on the stored history, written separately from the smoother: dynamic
// matrices, dense F and Q from the model, the tangent space of the attitude (the 4-vector q
// has a zero-variance norm direction), and an SVD pseudo-inverse of the predicted covariance.
Eigen::MatrixXd tangent_T(const Eigen::VectorXd& x) {
  Eigen::MatrixXd T = Eigen::MatrixXd::Zero(kSize - 1, kSize);
  T.block(0, 0, 3, 4) = 2.0 * quat_xi<double>(x.segment<4>(0)).transpose();
  T.block(3, 4, kSize - 4, kSize - 4).setIdentity();
  return T;
}
Eigen::MatrixXd tangent_B(const Eigen::VectorXd& x) {
  Eigen::MatrixXd B = Eigen::MatrixXd::Zero(kSize, kSize - 1);
  B.block(0, 0, 4, 3) = 0.5 * quat_xi<double>(x.segment<4>(0));
  B.block(4, 3, kSize - 4, kSize - 4).setIdentity();
  return B;
}

std::vector<Eigen::VectorXd> reference_smooth(const HistoryRing& ring, std::uint64_t first,
                                              std::uint64_t last, const FilterParams& params) {
  std::vector<Eigen::VectorXd> out(static_cast<size_t>(last - first + 1));
  Ekf::StateMat Pf;
  auto x_of = [](const HistoryEntry& e) {
    Eigen::VectorXd x(kSize);
    for (int i = 0; i < kSize; ++i) x(i) = e.x[i];
    return x;
  };
  Eigen::VectorXd xs = x_of(ring.at(last));
  unpack_upper(ring.at(last).P_packed, Pf);
  Eigen::MatrixXd Ps = tangent_T(xs) * Pf.cast<double>() * tangent_T(xs).transpose();
  out.back() = xs;
  for (std::uint64_t k = last; k > first; --k) {
    const HistoryEntry& e = ring.at(k - 1);
    const double dt = ring.at(k).dt_s;
    const Eigen::VectorXd x = x_of(e);
    unpack_upper(e.P_packed, Pf);
    const model::StateVec<double> xv = x;
    Eigen::VectorXd xp = model::transition<double>(xv, dt, params.process);
    Eigen::MatrixXd F = model::J_f_x<double>(xv, dt, ModelVariant::kCorrected, params.process);
    Eigen::MatrixXd Q = model::process_noise<double>(xv, dt, params.process);
    if (ring.at(k).status & kStatusVelocityReset) {
      // The forward filter re-initialised v at step k: as a transition, v_k = 0 + a fresh
      // noise of large variance, independent of x_{k-1}.
      xp.segment<3>(kVel.offset).setZero();
      F.middleRows<3>(kVel.offset).setZero();
      Q.middleRows<3>(kVel.offset).setZero();
      Q.middleCols<3>(kVel.offset).setZero();
      Q.block<3, 3>(kVel.offset, kVel.offset) = 1e4 * Eigen::Matrix3d::Identity();
    }
    const Eigen::MatrixXd Tk = tangent_T(x), Tp = tangent_T(xp);
    const Eigen::MatrixXd Pe = Tk * Pf.cast<double>() * Tk.transpose();
    const Eigen::MatrixXd Fe = Tp * F * tangent_B(x);
    const Eigen::MatrixXd Pp = Fe * Pe * Fe.transpose() + Tp * Q * Tp.transpose();
    const Eigen::VectorXd d = Pp.diagonal().cwiseMax(1e-300).cwiseSqrt().cwiseInverse();
    const Eigen::MatrixXd M = d.asDiagonal() * Pp * d.asDiagonal();
    Eigen::JacobiSVD<Eigen::MatrixXd> svd(M, Eigen::ComputeFullU | Eigen::ComputeFullV);
    Eigen::VectorXd inv = svd.singularValues();
    for (int i = 0; i < inv.size(); ++i)
      inv(i) = inv(i) > 1e-12 * svd.singularValues()(0) ? 1.0 / inv(i) : 0.0;
    const Eigen::MatrixXd C = Pe * Fe.transpose() * d.asDiagonal() * svd.matrixV() *
                              inv.asDiagonal() * svd.matrixU().transpose() * d.asDiagonal();
    Vec4<double> qs = xs.segment<4>(0);
    const Vec4<double> qp = xp.segment<4>(0);
    if (qs.dot(qp) < 0) qs = -qs;
    Eigen::VectorXd delta(kSize - 1);
    delta.head(3) = 2.0 * quat_xi<double>(qp).transpose() * (qs - qp);
    delta.tail(kSize - 4) = xs.tail(kSize - 4) - xp.tail(kSize - 4);
    const Eigen::VectorXd corr = C * delta;
    Eigen::VectorXd xn = x;
    // additive small-angle form here (the smoother composes quaternions): equal to first order
    xn.segment<4>(0) =
        (x.segment<4>(0) + 0.5 * quat_xi<double>(x.segment<4>(0)) * corr.head(3)).normalized();
    xn.tail(kSize - 4) += corr.tail(kSize - 4);
    xs = xn;
    Ps = Pe + C * (Ps - Pp) * C.transpose();
    out[static_cast<size_t>(k - 1 - first)] = xs;
  }
  return out;
}

struct Forward {
  std::vector<test::MotionSample> motion;
  FilterParams params;
  HistoryRing ring{20000};
};

// Largest |a - b| relative to the largest |b|.
double rel_diff(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return (a - b).cwiseAbs().maxCoeff() / std::max(b.cwiseAbs().maxCoeff(), 1e-300);
}

void run_forward(Forward& f, double duration_s, double accel_time_constant_s = 0.0,
                 double vel_walk_mps_per_sqrts = 0.0) {
  test::MotionOptions o;
  o.duration_s = duration_s;
  o.bias_accel_mps2 = Vec3<double>(0.05, -0.03, 0.08);
  o.bias_rate_radps = Vec3<double>(0.01, -0.005, 0.002);
  f.motion = test::make_motion(o);
  f.params = calibrated_params(o);
  f.params.process.accel_time_constant_s = accel_time_constant_s;
  f.params.process.vel_walk_mps_per_sqrts = vel_walk_mps_per_sqrts;
  Ekf ekf(f.params);
  for (size_t k = 0; k < f.motion.size(); ++k) {
    const auto& s = f.motion[k];
    const float dt = k ? 1e-3f : 0.0f;
    ekf.step(dt, s.accel_meas_mps2.cast<float>(), s.rate_meas_radps.cast<float>(), s.at_rest);
    f.ring.push(static_cast<std::int64_t>(k) * 1000000, dt, ekf.x(), ekf.P());
  }
}

/// Largest position (m) and attitude (rad) difference of smoothed samples from the reference's.
struct WorstDifference {
  double pos_m = 0, att_rad = 0;
};
WorstDifference worst_vs(const std::vector<SmoothedSample>& got,
                         const std::vector<Eigen::VectorXd>& ref) {
  WorstDifference w;
  for (size_t i = 0; i < got.size(); ++i) {
    const Eigen::VectorXd x = got[i].x.cast<double>();
    w.pos_m =
        std::max(w.pos_m, (x.segment<3>(kPos.offset) - ref[i].segment<3>(kPos.offset)).norm());
    w.att_rad =
        std::max(w.att_rad, quat_angle_between<double>(x.segment<4>(0), ref[i].segment<4>(0)));
  }
  return w;
}

}  // namespace

TEST_GROUP(Smoother){};

TEST(Smoother, MatchesDoubleReferenceWithHardZeroVelocity) {
  // the seed's random-walk a_g, the mean-reverting option (tau = 0.5 s), and velocity noise
  // (0.5 m/s/sqrt(s), with the mean-reverting a_g as configs/broad.toml combines them); the
  // backward pass in double and in float (smoother.precision), both against the dense
  // reference, and the float variances against the double ones
  const double cases[][2] = {{0.0, 0.0}, {0.5, 0.0}, {0.5, 0.5}};
  for (const auto& c : cases) {
    const double tau_s = c[0];
    Forward f;
    run_forward(f, 6.0, tau_s, c[1]);               // rest, movement, rest
    const std::uint64_t first = 1500, last = 4800;  // spans a movement with rests both sides
    const auto ref = reference_smooth(f.ring, first, last, f.params);
    std::vector<SmoothedSample> in_double;
    for (const SmootherPrecision precision :
         {SmootherPrecision::kDouble, SmootherPrecision::kFloat}) {
      const bool is_float = precision == SmootherPrecision::kFloat;
      std::vector<SmoothedSample> got(static_cast<size_t>(last - first + 1));
      RtsSmoother smoother(f.params, precision);
      const SmootherStats stats = smoother.smooth(
          f.ring, first, last,
          [&](const SmoothedSample& s) { got[static_cast<size_t>(s.index - first)] = s; });
      LONGS_EQUAL(last - first, stats.steps);
      double worst_pos = 0, worst_att = 0, worst_sigma = 0;
      for (size_t i = 0; i < got.size(); ++i) {
        const Eigen::VectorXd x = got[i].x.cast<double>();
        worst_pos = std::max(worst_pos,
                             (x.segment<3>(kPos.offset) - ref[i].segment<3>(kPos.offset)).norm());
        worst_att =
            std::max(worst_att, quat_angle_between<double>(x.segment<4>(0), ref[i].segment<4>(0)));
        CHECK(got[i].var.minCoeff() >= -1e-6f);
        if (is_float) {
          // sigma relative to double's, over the states outside the quaternion (its 4 variances
          // include a zero-variance norm direction)
          for (int j = kQuat.end(); j < kSize; ++j) {
            const double sd = std::sqrt(std::max(0.0f, in_double[i].var(j)));
            const double sf = std::sqrt(std::max(0.0f, got[i].var(j)));
            worst_sigma = std::max(worst_sigma, std::abs(sf - sd) / std::max(sd, 1e-30));
          }
        }
      }
      const std::string msg =
          std::string(is_float ? "float" : "double") + ", tau " + std::to_string(tau_s) +
          " s, velocity noise " + std::to_string(c[1]) +
          ": smoother vs double reference: position " + std::to_string(worst_pos * 1e3) +
          " mm, attitude " + std::to_string(worst_att / kDegToRad) + " deg, singular pivots " +
          std::to_string(stats.singular_directions) +
          (is_float ? ", sigma vs the double pass " + std::to_string(worst_sigma * 100) + " %"
                    : std::string());
      UT_PRINT(msg.c_str());
      CHECK_TEXT(worst_pos < 1e-3, msg.c_str());
      CHECK_TEXT(worst_att < 0.01 * kDegToRad, msg.c_str());
      if (is_float) CHECK_TEXT(worst_sigma < 0.01, msg.c_str());
      in_double = got;
    }
    // the history does hold hard zero-velocity updates (v variance near R = 1e-8)
    Ekf::StateMat P;
    unpack_upper(f.ring.at(4500).P_packed, P);
    CHECK(P(kVel.offset, kVel.offset) < 1e-7f);
  }
}

TEST(Smoother, StateAloneMatchesTheDoubleReferenceAndTheFilteredVarianceBoundsTheSmoothed) {
  // smoother.covariance = "filtered": the state recursion alone (C delta from one vector solve)
  // must give the dense double reference's states as closely as the covariance pass does, and
  // its rows carry the filtered variance. That variance is an upper bound of the smoothed one
  // (P_s = P + C (P_s,next - P_pred) C^T with P_s,next <= P_pred): checked on the covariance
  // pass's own output, state by state, outside the quaternion (whose 4 variances include the
  // zero-variance norm direction).
  Forward f;
  run_forward(f, 6.0);  // rest, movement, rest, hard zero-velocity updates
  const std::uint64_t first = 1500, last = 4800;
  const auto ref = reference_smooth(f.ring, first, last, f.params);
  for (const SmootherPrecision precision :
       {SmootherPrecision::kDouble, SmootherPrecision::kFloat}) {
    std::vector<SmoothedSample> alone(static_cast<size_t>(last - first + 1)), full = alone;
    const SmootherStats stats = RtsSmoother(f.params, precision, SmootherCovariance::kFiltered)
                                    .smooth(f.ring, first, last, [&](const SmoothedSample& s) {
                                      alone[static_cast<size_t>(s.index - first)] = s;
                                    });
    RtsSmoother(f.params, precision, SmootherCovariance::kSmoothed)
        .smooth(f.ring, first, last,
                [&](const SmoothedSample& s) { full[static_cast<size_t>(s.index - first)] = s; });
    LONGS_EQUAL(last - first, stats.steps);
    const WorstDifference vs_ref = worst_vs(alone, ref);
    double worst_vs_full = 0, worst_ratio = 0, mean_ratio = 0;
    int n_ratio = 0;
    for (size_t i = 0; i < alone.size(); ++i) {
      worst_vs_full = std::max(
          worst_vs_full, (alone[i].x.segment<3>(kPos.offset) - full[i].x.segment<3>(kPos.offset))
                             .cast<double>()
                             .norm());
      const HistoryEntry& e = f.ring.at(first + i);
      for (int j = 0; j < kSize; ++j)
        CHECK_EQUAL(e.P_packed[packed_diagonal_index(j)], alone[i].var(j));  // the filter's
      for (int j = kQuat.end(); j < kSize; ++j) {
        const double filtered = alone[i].var(j), smoothed = full[i].var(j);
        if (!(filtered > 0.0)) continue;
        worst_ratio = std::max(worst_ratio, smoothed / filtered);
        mean_ratio += smoothed / filtered;
        ++n_ratio;
      }
    }
    mean_ratio /= n_ratio;
    const std::string msg =
        std::string(precision == SmootherPrecision::kFloat ? "float" : "double") +
        ": state alone vs double reference: position " + std::to_string(vs_ref.pos_m * 1e3) +
        " mm, attitude " + std::to_string(vs_ref.att_rad / kDegToRad) +
        " deg; vs the covariance pass: position " + std::to_string(worst_vs_full * 1e3) +
        " mm; smoothed / filtered variance: largest " + std::to_string(worst_ratio) + ", mean " +
        std::to_string(mean_ratio);
    UT_PRINT(msg.c_str());
    CHECK_TEXT(vs_ref.pos_m < 1e-3, msg.c_str());
    CHECK_TEXT(vs_ref.att_rad < 0.01 * kDegToRad, msg.c_str());
    CHECK_TEXT(worst_vs_full < 1e-3, msg.c_str());
    CHECK_TEXT(worst_ratio <= 1.0 + 1e-3, msg.c_str());  // a bound (to float rounding)
    CHECK_TEXT(mean_ratio < 0.9, msg.c_str());           // and one the smoother tightens
  }
}

TEST(Smoother, VelocityResetCutsTheGainAsTheDoubleReference) {
  // An overconfident forward run (accelerometer bias 0.3 m/s^2 off, P0 1e-4) with the NIS
  // reset: the steps that reset carry kStatusVelocityReset in the history. The smoother must
  // equal the double reference that writes the reset as a transition (v's rows of F zero, a
  // large fresh variance, v predicted as 0). The same history without the flag must not: the
  // smoother reads it.
  test::MotionOptions o;
  o.duration_s = 6.0;
  o.bias_accel_mps2 = Vec3<double>(0.05, -0.03, 0.08);
  o.bias_rate_radps = Vec3<double>(0.01, -0.005, 0.002);
  const auto motion = test::make_motion(o);
  FilterParams params = calibrated_params(o);
  for (int i = 0; i < 3; ++i) {
    params.initial.bias_accel_mps2.value[i] += 0.3;
    params.initial.bias_accel_mps2.sigma[i] = 1e-4;
  }
  params.safeguards.velocity_reset_nis = 100.0;
  Ekf ekf(params);
  HistoryRing ring(motion.size());
  std::uint64_t reset_k = 0;
  for (size_t k = 0; k < motion.size(); ++k) {
    const auto& m = motion[k];
    const float dt = k ? 1e-3f : 0.0f;
    const unsigned status =
        ekf.step(dt, m.accel_meas_mps2.cast<float>(), m.rate_meas_radps.cast<float>(), m.at_rest);
    ring.push(static_cast<std::int64_t>(k) * 1000000, dt, ekf.x(), ekf.P(), status);
    if ((status & kStatusVelocityReset) && reset_k == 0) reset_k = k;
  }
  CHECK(reset_k > 3000 && reset_k < 4100);  // the rest after the 2-4 s movement
  const std::uint64_t first = 1500, last = 4800;
  const auto ref = reference_smooth(ring, first, last, params);
  for (const auto& [precision, covariance] :
       {std::pair{SmootherPrecision::kDouble, SmootherCovariance::kSmoothed},
        std::pair{SmootherPrecision::kFloat, SmootherCovariance::kSmoothed},
        std::pair{SmootherPrecision::kFloat, SmootherCovariance::kFiltered}}) {
    std::vector<SmoothedSample> got(static_cast<size_t>(last - first + 1));
    RtsSmoother smoother(params, precision, covariance);
    smoother.smooth(ring, first, last, [&](const SmoothedSample& s) {
      got[static_cast<size_t>(s.index - first)] = s;
    });
    double worst_pos = 0, worst_att = 0, worst_vel = 0;
    for (size_t i = 0; i < got.size(); ++i) {
      const Eigen::VectorXd x = got[i].x.cast<double>();
      worst_pos =
          std::max(worst_pos, (x.segment<3>(kPos.offset) - ref[i].segment<3>(kPos.offset)).norm());
      worst_vel =
          std::max(worst_vel, (x.segment<3>(kVel.offset) - ref[i].segment<3>(kVel.offset)).norm());
      worst_att =
          std::max(worst_att, quat_angle_between<double>(x.segment<4>(0), ref[i].segment<4>(0)));
    }
    const HistoryEntry& before = ring.at(reset_k - 1);
    const Vec3<double> v_filt(before.x[kVel.offset], before.x[kVel.offset + 1],
                              before.x[kVel.offset + 2]);
    const Vec3<double> v_smooth =
        got[static_cast<size_t>(reset_k - 1 - first)].x.segment<3>(kVel.offset).cast<double>();
    const std::string msg =
        std::string(precision == SmootherPrecision::kFloat ? "float" : "double") +
        (covariance == SmootherCovariance::kFiltered ? ", state alone" : "") + ": reset at step " +
        std::to_string(reset_k) + ", |v| filtered before it " + std::to_string(v_filt.norm()) +
        " m/s, smoothed " + std::to_string(v_smooth.norm()) +
        " m/s; vs double reference: position " + std::to_string(worst_pos * 1e3) +
        " mm, velocity " + std::to_string(worst_vel * 1e3) + " mm/s, attitude " +
        std::to_string(worst_att / kDegToRad) + " deg";
    UT_PRINT(msg.c_str());
    CHECK_TEXT(v_filt.norm() > 0.1, msg.c_str());
    CHECK_TEXT(worst_pos < 1e-3, msg.c_str());
    CHECK_TEXT(worst_vel < 1e-3, msg.c_str());
    CHECK_TEXT(worst_att < 0.01 * kDegToRad, msg.c_str());

    HistoryRing unflagged(ring.size());
    for (std::uint64_t k = 0; k < ring.total_pushed(); ++k) {
      const HistoryEntry& e = ring.at(k);
      Ekf::StateVec x;
      Ekf::StateMat P;
      for (int i = 0; i < kSize; ++i) x(i) = e.x[i];
      unpack_upper(e.P_packed, P);
      unflagged.push(e.time_ns, e.dt_s, x, P, e.status & ~kStatusVelocityReset);
    }
    double moved_m = 0;
    smoother.smooth(unflagged, first, last, [&](const SmoothedSample& s) {
      const size_t i = static_cast<size_t>(s.index - first);
      moved_m = std::max(
          moved_m,
          (s.x.segment<3>(kPos.offset).cast<double>() - ref[i].segment<3>(kPos.offset)).norm());
    });
    const std::string msg2 = "without the flag: position differs from the reference by " +
                             std::to_string(moved_m * 1e3) + " mm";
    UT_PRINT(msg2.c_str());
    CHECK_TEXT(moved_m > 0.1, msg2.c_str());
  }
}

TEST(Smoother, ReducesPositionErrorOfTheForwardFilter) {
  Forward f;
  run_forward(f, 10.0);
  const std::uint64_t first = 0, last = f.ring.total_pushed() - 1;
  double fwd2 = 0, smo2 = 0;
  RtsSmoother smoother(f.params);
  smoother.smooth(f.ring, first, last, [&](const SmoothedSample& s) {
    const auto& truth = f.motion[static_cast<size_t>(s.index)];
    const Vec3<double> ps = s.x.segment<3>(kPos.offset).cast<double>();
    Vec3<double> pf;
    for (int i = 0; i < 3; ++i) pf(i) = f.ring.at(s.index).x[kPos.offset + i];
    smo2 += (ps - truth.pos_global_m).squaredNorm();
    fwd2 += (pf - truth.pos_global_m).squaredNorm();
    DOUBLES_EQUAL(1.0, s.x.segment<4>(0).norm(), 1e-5);
  });
  const std::string msg =
      "position RMS forward " +
      std::to_string(std::sqrt(fwd2 / static_cast<double>(last + 1)) * 1e3) + " mm, smoothed " +
      std::to_string(std::sqrt(smo2 / static_cast<double>(last + 1)) * 1e3) + " mm";
  UT_PRINT(msg.c_str());
  CHECK_TEXT(smo2 < fwd2, msg.c_str());
}

TEST(Smoother, StructuredProductsEqualDenseOnes) {
  // to_tangent, predict_tangent and full_variance use the block structure of T, F, B and Q;
  // here they are held against the dense products T P T^T, (T_p F B_k) P_e (...)^T + T_p Q T_p^T
  // and B P B^T, on random states and covariances, including |w| = 0 and dt = 0.
  std::mt19937 rng(7);
  std::normal_distribution<double> n01(0.0, 1.0);
  const double rates[] = {0.0, 1e-8, 1e-4, 1.0, 20.0};
  const double dts[] = {1e-3, 1e-2, 0.0};
  int cases = 0;
  for (double rate : rates) {
    for (double dt : dts) {
      for (int variant = 0; variant < 4; ++variant) {
        const bool cross = variant != 1;
        model::StateVec<double> x;
        for (int i = 0; i < kSize; ++i) x(i) = n01(rng);
        x.segment<4>(0) *= (cases % 3 == 0 ? 1.0 : 1.0 + 1e-3 * n01(rng)) / x.segment<4>(0).norm();
        Vec3<double> w(n01(rng), n01(rng), n01(rng));
        x.segment<3>(kRate.offset) = rate * w.normalized();
        Eigen::MatrixXd A = Eigen::MatrixXd::NullaryExpr(kSize, kSize, [&] { return n01(rng); });
        const RtsSmoother::StateMatD P = A * A.transpose();
        ProcessNoise noise;
        noise.quat_rate_cross_term = cross;
        if (variant == 2) noise.accel_time_constant_s = 0.02;  // mean-reverting a_g, decay < 1
        if (variant == 3) noise.vel_walk_mps_per_sqrts = 0.7;  // velocity noise: v, p blocks of Q

        const Eigen::MatrixXd Tk = tangent_T(x), Bk = tangent_B(x);
        const RtsSmoother::ErrMat Pe = RtsSmoother::to_tangent(x, P);
        const Eigen::MatrixXd Pe_dense = Tk * P * Tk.transpose();
        CHECK_TEXT(rel_diff(Pe, Pe_dense) < 1e-12, "to_tangent");

        RtsSmoother::TangentPrediction pr;
        RtsSmoother::predict_tangent(x, dt, noise, Pe, pr);
        const model::StateVec<double> xp = model::transition<double>(x, dt, noise);
        CHECK_TEXT(rel_diff(pr.x_pred, xp) < 1e-15, "x_pred");
        const Eigen::MatrixXd Tp = tangent_T(xp);
        const Eigen::MatrixXd Fe =
            Tp * model::J_f_x<double>(x, dt, ModelVariant::kCorrected, noise) * Bk;
        const Eigen::MatrixXd PFt_dense = Pe_dense * Fe.transpose();
        const Eigen::MatrixXd Pp_dense =
            Fe * PFt_dense + Tp * model::process_noise<double>(x, dt, noise) * Tp.transpose();
        CHECK_TEXT(rel_diff(pr.PFt, PFt_dense) < 1e-12, "P_e F_e^T");
        CHECK_TEXT(rel_diff(pr.P_pred, Pp_dense) < 1e-12, "P_pred");
        CHECK_TEXT(pr.P_pred == pr.P_pred.transpose(), "P_pred exactly symmetric");

        const Eigen::VectorXd var_dense = (Bk * Pe_dense * Bk.transpose()).diagonal();
        const Eigen::VectorXd var = RtsSmoother::full_variance(x, Pe).cast<double>();
        CHECK_TEXT(rel_diff(var, var_dense) < 1e-6, "full_variance (float output)");
        ++cases;
      }
    }
  }
  LONGS_EQUAL(60, cases);
}

TEST(Smoother, RankDeficientPredictionMatchesPseudoInverse) {
  // A direction with exactly zero predicted variance (here: the gyro bias, zero in P and no
  // process noise) must get no gain, and the rest must equal the SVD pseudo-inverse smoother.
  Forward f;
  run_forward(f, 6.0);
  f.params.process.bias_rate_walk_radps_per_sqrts = 0.0;
  HistoryRing ring(f.ring.size());
  for (std::uint64_t k = 0; k < f.ring.total_pushed(); ++k) {
    const HistoryEntry& e = f.ring.at(k);
    Ekf::StateVec x;
    Ekf::StateMat P;
    for (int i = 0; i < kSize; ++i) x(i) = e.x[i];
    unpack_upper(e.P_packed, P);
    P.middleRows<3>(kBiasRate.offset).setZero();
    P.middleCols<3>(kBiasRate.offset).setZero();
    ring.push(e.time_ns, e.dt_s, x, P);
  }
  const std::uint64_t first = 1500, last = 4800;
  const auto ref = reference_smooth(ring, first, last, f.params);
  for (const SmootherPrecision precision :
       {SmootherPrecision::kDouble, SmootherPrecision::kFloat}) {
    std::vector<SmoothedSample> got(static_cast<size_t>(last - first + 1));
    RtsSmoother smoother(f.params, precision);
    const SmootherStats stats = smoother.smooth(ring, first, last, [&](const SmoothedSample& s) {
      got[static_cast<size_t>(s.index - first)] = s;
    });
    LONGS_EQUAL(3 * (last - first), stats.singular_directions);
    double worst_pos = 0, worst_att = 0;
    for (size_t i = 0; i < got.size(); ++i) {
      const Eigen::VectorXd x = got[i].x.cast<double>();
      worst_pos =
          std::max(worst_pos, (x.segment<3>(kPos.offset) - ref[i].segment<3>(kPos.offset)).norm());
      worst_att =
          std::max(worst_att, quat_angle_between<double>(x.segment<4>(0), ref[i].segment<4>(0)));
      CHECK(got[i].var.minCoeff() >= -1e-6f);
      for (int k = 0; k < 3; ++k) {  // no gain: the gyro bias stays the filtered one
        CHECK(ring.at(first + i).x[kBiasRate.offset + k] == got[i].x(kBiasRate.offset + k));
      }
    }
    const std::string msg =
        std::string(precision == SmootherPrecision::kFloat ? "float" : "double") +
        ": rank-deficient smoother vs double reference: position " +
        std::to_string(worst_pos * 1e3) + " mm, attitude " + std::to_string(worst_att / kDegToRad) +
        " deg";
    UT_PRINT(msg.c_str());
    CHECK_TEXT(worst_pos < 1e-3, msg.c_str());
    CHECK_TEXT(worst_att < 0.01 * kDegToRad, msg.c_str());
  }
}

TEST(Smoother, NoHeapAllocationPerStep) {
  Forward f;
  run_forward(f, 3.0);
  for (const auto& [precision, covariance] :
       {std::pair{SmootherPrecision::kDouble, SmootherCovariance::kSmoothed},
        std::pair{SmootherPrecision::kFloat, SmootherCovariance::kSmoothed},
        std::pair{SmootherPrecision::kFloat, SmootherCovariance::kFiltered}}) {
    RtsSmoother smoother(f.params, precision, covariance);
    float sink = 0.0f;
    GlobalMemoryAccountant accountant;
    accountant.start();
    Eigen::internal::set_is_malloc_allowed(false);  // Eigen asserts on any allocation
    const SmootherStats stats =
        smoother.smooth(f.ring, 1000, 2500, [&](const SmoothedSample& s) { sink += s.x(0); });
    Eigen::internal::set_is_malloc_allowed(true);
    accountant.stop();
    STRCMP_CONTAINS("has not noticed any allocations", accountant.report().asCharString());
    LONGS_EQUAL(1500, stats.steps);
    CHECK(std::isfinite(sink));
  }
}
