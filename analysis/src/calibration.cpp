#include "jumptrack/analysis/calibration.hpp"
#include "jumptrack/core/constants.hpp"

#include <Eigen/Dense>
#include <Eigen/SVD>
#include <unsupported/Eigen/NonLinearOptimization>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

namespace jt::calib {

namespace {

constexpr int kAccelParams = 9;  // b_a, s_a, misalignment: the fitted part of Param

const char* const kParamNames[kParamCount] = {"bias_accel_x_mps2",
                                              "bias_accel_y_mps2",
                                              "bias_accel_z_mps2",
                                              "scale_accel_x",
                                              "scale_accel_y",
                                              "scale_accel_z",
                                              "misalignment_accel_yz_rad",
                                              "misalignment_accel_zx_rad",
                                              "misalignment_accel_xy_rad",
                                              "bias_rate_x_radps",
                                              "bias_rate_y_radps",
                                              "bias_rate_z_radps"};

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using VecX = Eigen::VectorXd;
using MatX = Eigen::MatrixXd;

// The 9 accelerometer parameters as a vector, in Param order.
VecX to_vector(const SensorErrors& e) {
  VecX p(kAccelParams);
  for (int i = 0; i < 3; ++i) {
    p(i) = e.bias_accel_mps2[i];
    p(3 + i) = e.scale_accel[i];
    p(6 + i) = e.misalignment_accel_rad[i];
  }
  return p;
}

void from_vector(const VecX& p, SensorErrors& e) {
  for (int i = 0; i < 3; ++i) {
    e.bias_accel_mps2[i] = p(i);
    e.scale_accel[i] = p(3 + i);
    e.misalignment_accel_rad[i] = p(6 + i);
  }
}

// dM/dm_j: m = {yz, zx, xy}, each enters two symmetric entries with weight 1/2.
Mat3 dM(int j) {
  static const int rows[3][2] = {{1, 2}, {2, 0}, {0, 1}};
  Mat3 d = Mat3::Zero();
  d(rows[j][0], rows[j][1]) = 0.5;
  d(rows[j][1], rows[j][0]) = 0.5;
  return d;
}

// Residuals |M^-1 ((a_k - b) / s)| - g over the free parameters; the others stay at `full`.
struct GravityFunctor {
  const std::vector<StaticPose>* poses;
  std::vector<int> free;  // indices into the 9 accelerometer parameters
  VecX full;
  double g;

  Eigen::Index inputs() const { return static_cast<Eigen::Index>(free.size()); }
  Eigen::Index values() const { return static_cast<Eigen::Index>(poses->size()); }

  VecX expand(const VecX& x) const {
    VecX p = full;
    for (std::size_t i = 0; i < free.size(); ++i) p(free[i]) = x(static_cast<Eigen::Index>(i));
    return p;
  }

  int operator()(const VecX& x, VecX& fvec) const {
    SensorErrors e;
    from_vector(expand(x), e);
    for (std::size_t k = 0; k < poses->size(); ++k)
      fvec(static_cast<Eigen::Index>(k)) =
          corrected_accel((*poses)[k].accel_mean_sensor_mps2, e).norm() - g;
    return 0;
  }

  // Full 9-column Jacobian at parameters p.
  MatX jacobian_full(const VecX& p) const {
    SensorErrors e;
    from_vector(p, e);
    const Mat3 Minv = misalignment_matrix(e).inverse();
    MatX J(static_cast<Eigen::Index>(poses->size()), kAccelParams);
    for (std::size_t k = 0; k < poses->size(); ++k) {
      const Vec3& a = (*poses)[k].accel_mean_sensor_mps2;
      Vec3 d;
      for (int i = 0; i < 3; ++i) d(i) = (a(i) - e.bias_accel_mps2[i]) / e.scale_accel[i];
      const Vec3 f = Minv * d;
      const double n = f.norm();
      const Vec3 dn_df = n > 0.0 ? Vec3(f / n) : Vec3::Zero();
      const Eigen::Index r = static_cast<Eigen::Index>(k);
      for (int i = 0; i < 3; ++i) {
        // d/db_i: f = M^-1 d, dd/db_i = -e_i / s_i; d/ds_i: dd/ds_i = -e_i d_i / s_i.
        J(r, i) = -dn_df.dot(Minv.col(i)) / e.scale_accel[i];
        J(r, 3 + i) = -dn_df.dot(Minv.col(i)) * d(i) / e.scale_accel[i];
        // d(M^-1)/dm = -M^-1 dM M^-1.
        J(r, 6 + i) = -dn_df.dot(Minv * dM(i) * f);
      }
    }
    return J;
  }

  int df(const VecX& x, MatX& fjac) const {
    const MatX J = jacobian_full(expand(x));
    for (std::size_t i = 0; i < free.size(); ++i)
      fjac.col(static_cast<Eigen::Index>(i)) = J.col(free[i]);
    return 0;
  }
};

// Column units: the change of each parameter that matters about equally (1 % of g for a bias,
// 1 % of scale, 10 mrad of misalignment), so that the condition number compares like with like.
double param_unit(int p, double g) { return p < 3 ? 0.01 * g : 0.01; }

struct Conditioning {
  int rank = 0;
  double condition = std::numeric_limits<double>::infinity();
  VecX weakest;  // right singular vector of the smallest singular value (over the columns given)
};

Conditioning conditioning(const MatX& J_full, const std::vector<int>& cols, double g) {
  Conditioning c;
  const Eigen::Index n = static_cast<Eigen::Index>(cols.size());
  if (n == 0) {
    c.condition = 1.0;
    return c;
  }
  MatX Js(J_full.rows(), n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const int p = cols[static_cast<std::size_t>(i)];
    Js.col(i) = J_full.col(p) * param_unit(p, g);
  }
  // SVD of J^T J (n x n) so that fewer poses than parameters still gives n singular values.
  const MatX JtJ = Js.transpose() * Js;
  Eigen::JacobiSVD<MatX> svd(JtJ, Eigen::ComputeFullV);
  const VecX& sv = svd.singularValues();
  const double smax = sv(0);
  for (Eigen::Index i = 0; i < sv.size(); ++i)
    if (sv(i) > smax * 1e-12 && sv(i) > 0.0) ++c.rank;
  c.condition = sv(n - 1) > 0.0 ? smax / sv(n - 1) : std::numeric_limits<double>::infinity();
  c.weakest = svd.matrixV().col(n - 1);
  return c;
}

std::string fmt_g(double v, const char* f = "%.4g") {
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

// The advice for a missing face: the face pointing down is the opposite of the axis up.
std::string missing_face_advice(const Face& f) {
  const char axis = "xyz"[f.axis];
  const char down_sign = f.sign > 0 ? '-' : '+';
  return std::string("no pose with ") + f.label() + " (" + down_sign + axis +
         " face down); turn the sensor so that its " + down_sign + axis +
         " face points down and hold it still for 2 s";
}

}  // namespace

const char* param_name(int param) {
  return param >= 0 && param < kParamCount ? kParamNames[param] : "?";
}

std::string Face::label() const { return std::string(sign > 0 ? "+" : "-") + "xyz"[axis] + " up"; }

std::array<Face, 6> all_faces() {
  return {Face{0, 1}, Face{0, -1}, Face{1, 1}, Face{1, -1}, Face{2, 1}, Face{2, -1}};
}

Mat3 misalignment_matrix(const SensorErrors& e) {
  const double yz = 0.5 * e.misalignment_accel_rad[0];
  const double zx = 0.5 * e.misalignment_accel_rad[1];
  const double xy = 0.5 * e.misalignment_accel_rad[2];
  Mat3 m;
  m << 1.0, xy, zx,  //
      xy, 1.0, yz,   //
      zx, yz, 1.0;
  return m;
}

Vec3 corrected_accel(const Vec3& a, const SensorErrors& e) {
  Vec3 d;
  for (int i = 0; i < 3; ++i) d(i) = (a(i) - e.bias_accel_mps2[i]) / e.scale_accel[i];
  return misalignment_matrix(e).inverse() * d;
}

Vec3 correct_misalignment(const Vec3& a, const SensorErrors& e) {
  const Vec3 f = corrected_accel(a, e);
  Vec3 out;
  for (int i = 0; i < 3; ++i) out(i) = e.scale_accel[i] * f(i) + e.bias_accel_mps2[i];
  return out;
}

Vec3 correct_rate_scale(const Vec3& w, const SensorErrors& e) {
  Vec3 out;
  for (int i = 0; i < 3; ++i)
    out(i) = (w(i) - e.bias_rate_radps[i]) / e.scale_rate[i] + e.bias_rate_radps[i];
  return out;
}

Face nearest_face(const Vec3& up, double tolerance_deg, bool& within) {
  Face f;
  Eigen::Index axis = 0;
  up.cwiseAbs().maxCoeff(&axis);
  f.axis = static_cast<int>(axis);
  f.sign = up(axis) >= 0.0 ? 1 : -1;
  const double n = up.norm();
  within = n > 0.0 && std::abs(up(axis)) / n >= std::cos(tolerance_deg * kPi / 180.0);
  return f;
}

std::vector<StaticPose> find_static_poses(const std::vector<ImuSample>& imu,
                                          const RestDetectorParams& rest,
                                          const CalibrationOptions& o,
                                          const SensorErrors& correction, double edge_trim_s) {
  std::vector<StaticPose> poses;
  if (imu.empty()) return poses;
  RestDetectorParams p = rest;
  p.min_rest_s = o.min_static_s;
  p.gravity_mps2 = o.gravity_mps2;
  RestDetector detector(p);

  // Averages samples with begin_ns <= t <= end_ns (finite, not saturated).
  auto average = [&](std::int64_t begin_ns, std::int64_t end_ns) {
    StaticPose pose;
    pose.begin_ns = begin_ns;
    pose.end_ns = end_ns;
    Vec3 sa = Vec3::Zero(), sw = Vec3::Zero(), sa2 = Vec3::Zero(), sw2 = Vec3::Zero();
    const auto first =
        std::lower_bound(imu.begin(), imu.end(), begin_ns,
                         [](const ImuSample& s, std::int64_t t) { return s.time_ns < t; });
    int n = 0;
    for (auto it = first; it != imu.end() && it->time_ns <= end_ns; ++it) {
      if (it->flags & kFlagSaturatedAny) continue;
      const Vec3 a(it->accel_sensor_mps2[0], it->accel_sensor_mps2[1], it->accel_sensor_mps2[2]);
      const Vec3 w(it->rate_sensor_radps[0], it->rate_sensor_radps[1], it->rate_sensor_radps[2]);
      if (!a.allFinite() || !w.allFinite()) continue;
      sa += a;
      sw += w;
      sa2 += a.cwiseAbs2();
      sw2 += w.cwiseAbs2();
      ++n;
    }
    pose.samples = n;
    if (n > 0) {
      const double dn = static_cast<double>(n);
      pose.accel_mean_sensor_mps2 = sa / dn;
      pose.rate_mean_sensor_radps = sw / dn;
      pose.accel_std_mps2 =
          (sa2 / dn - pose.accel_mean_sensor_mps2.cwiseAbs2()).cwiseMax(0.0).cwiseSqrt();
      pose.rate_std_radps =
          (sw2 / dn - pose.rate_mean_sensor_radps.cwiseAbs2()).cwiseMax(0.0).cwiseSqrt();
    }
    return pose;
  };

  const std::int64_t trim_ns = static_cast<std::int64_t>(edge_trim_s * 1e9);
  const std::int64_t min_ns = static_cast<std::int64_t>(o.min_static_s * 1e9);
  bool in_rest = false;
  std::int64_t rest_begin_ns = 0, last_rest_ns = 0, previous_ns = imu.front().time_ns;
  double window_s = 0.0;  // the detector's window in time, from the mean sample interval
  if (imu.size() > 1)
    window_s = static_cast<double>(imu.back().time_ns - imu.front().time_ns) * 1e-9 /
               static_cast<double>(imu.size() - 1) * static_cast<double>(p.window_samples);
  const std::int64_t window_ns = static_cast<std::int64_t>(window_s * 1e9);

  auto close = [&]() {
    // The detector flags rest min_static_s after T fell below the threshold: move the start back
    // by that; the end is a window late (the motion was already in the window).
    const std::int64_t b = rest_begin_ns - min_ns + window_ns + trim_ns;
    const std::int64_t e = last_rest_ns - window_ns - trim_ns;
    if (e > b) {
      StaticPose pose = average(b, e);
      if (pose.samples > 0) poses.push_back(pose);
    }
  };

  for (const auto& s : imu) {
    const double dt_s = static_cast<double>(s.time_ns - previous_ns) * 1e-9;
    previous_ns = s.time_ns;
    const Vec3 a(s.accel_sensor_mps2[0], s.accel_sensor_mps2[1], s.accel_sensor_mps2[2]);
    const Vec3 w(s.rate_sensor_radps[0], s.rate_sensor_radps[1], s.rate_sensor_radps[2]);
    const Vec3 f = corrected_accel(a, correction);
    Vec3 wc;
    for (int i = 0; i < 3; ++i)
      wc(i) = (w(i) - correction.bias_rate_radps[i]) / correction.scale_rate[i];
    const bool rest_now =
        detector.update(f.cast<float>(), wc.cast<float>(), static_cast<float>(dt_s));
    if (rest_now && !in_rest) rest_begin_ns = s.time_ns;
    if (rest_now) last_rest_ns = s.time_ns;
    if (!rest_now && in_rest) close();
    in_rest = rest_now;
  }
  if (in_rest) {
    last_rest_ns += window_ns;  // the recording ended at rest: nothing late to drop
    close();
  }
  return poses;
}

std::vector<Face> faces_of(const std::vector<StaticPose>& poses, const CalibrationOptions& o) {
  std::vector<Face> seen;
  for (const auto& p : poses) {
    bool within = false;
    const Face f = nearest_face(corrected_accel(p.accel_mean_sensor_mps2, o.nominal),
                                o.face_tolerance_deg, within);
    if (within && std::find(seen.begin(), seen.end(), f) == seen.end()) seen.push_back(f);
  }
  return seen;
}

Result<CalibrationResult> fit_calibration(const std::vector<StaticPose>& poses,
                                          const CalibrationOptions& o) {
  if (!(o.gravity_mps2 > 0.0) || !std::isfinite(o.gravity_mps2))
    return Status::failure("gravity_mps2 = " + fmt_g(o.gravity_mps2) +
                           " must be a positive number (e.g. 9.80665)");
  if (poses.empty())
    return Status::failure("no static interval of at least " + fmt_g(o.min_static_s) +
                           " s found; put the sensor down on each of its six faces in turn and "
                           "hold it still for 2 s each");
  for (int i = 0; i < 3; ++i)
    if (!(o.nominal.scale_accel[i] > 0.0) || !(o.nominal.scale_rate[i] > 0.0))
      return Status::failure("the nominal sensitivities must be positive");

  const double g = o.gravity_mps2;
  CalibrationResult r;
  r.gravity_mps2 = g;
  r.poses = static_cast<int>(poses.size());
  r.errors = o.nominal;

  // Observability, part 1: the directions gravity took.
  r.observability.faces_seen = faces_of(poses, o);
  for (const Face& f : all_faces())
    if (std::find(r.observability.faces_seen.begin(), r.observability.faces_seen.end(), f) ==
        r.observability.faces_seen.end())
      r.observability.faces_missing.push_back(f);

  // Start: nominal; bias and scale of an axis that saw both +g and -g from the extremes.
  VecX p0 = to_vector(o.nominal);
  for (int i = 0; i < 3; ++i) {
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (const auto& p : poses) {
      lo = std::min(lo, p.accel_mean_sensor_mps2(i));
      hi = std::max(hi, p.accel_mean_sensor_mps2(i));
    }
    const double span =
        (hi - lo) / (2.0 * g * o.nominal.scale_accel[i]);  // ~1 when both faces seen
    if (span > 0.8 && span < 1.25) {
      p0(i) = 0.5 * (hi + lo);
      p0(3 + i) = (hi - lo) / (2.0 * g);
    }
  }

  // Observability, part 2: rank and condition of J^T J at the start.
  GravityFunctor fn{&poses, {}, p0, g};
  for (int p = 0; p < (o.fit_misalignment ? 9 : 6); ++p) fn.free.push_back(p);
  r.observability.parameters = static_cast<int>(fn.free.size());
  const MatX J0 = fn.jacobian_full(p0);
  Conditioning c = conditioning(J0, fn.free, g);
  r.observability.rank = c.rank;
  r.observability.condition = c.condition;
  std::vector<int> free = fn.free;
  while (!free.empty() && !(c.condition <= o.max_condition)) {
    // Drop the parameter that dominates the weakest direction; on a near tie prefer to keep a
    // bias (its error is the larger one in practice) and drop the scale or misalignment.
    Eigen::Index worst = 0;
    const VecX v = c.weakest.cwiseAbs();
    for (Eigen::Index i = 1; i < v.size(); ++i)
      if (v(i) >= 0.95 * v(worst)) worst = i;
    r.observability.unobservable.push_back(free[static_cast<std::size_t>(worst)]);
    free.erase(free.begin() + worst);
    c = conditioning(J0, free, g);
  }
  std::sort(r.observability.unobservable.begin(), r.observability.unobservable.end());

  if (!r.observability.unobservable.empty() && !o.observable_only) {
    std::string msg = "the " + std::to_string(poses.size()) + " static poses cannot determine ";
    for (std::size_t i = 0; i < r.observability.unobservable.size(); ++i)
      msg += (i ? ", " : "") + std::string(param_name(r.observability.unobservable[i]));
    msg += " (rank " + std::to_string(r.observability.rank) + " of " +
           std::to_string(r.observability.parameters) + ", condition " +
           fmt_g(r.observability.condition, "%.3g") + ")";
    bool misalignment = false;
    for (int p : r.observability.unobservable) misalignment = misalignment || p >= kMisalignYZ;
    for (const Face& f : r.observability.faces_missing) msg += "; " + missing_face_advice(f);
    if (misalignment)
      msg +=
          "; the misalignment angles need poses between the faces: tilt the sensor by about 45 deg "
          "between two axes (halfway between +x up and +y up, +y up and +z up, +z up and +x up) "
          "and "
          "hold it still for 2 s each";
    msg += "; or fit only the observable parameters (observable_only, --observable-only)";
    return Status::failure(msg);
  }
  if (free.empty())
    return Status::failure("no accelerometer parameter is observable from these poses");

  // Levenberg-Marquardt over the observable parameters (the others stay at nominal).
  VecX full = to_vector(o.nominal);
  for (int p : free) full(p) = p0(p);
  GravityFunctor fit{&poses, free, full, g};
  VecX x(static_cast<Eigen::Index>(free.size()));
  for (std::size_t i = 0; i < free.size(); ++i) x(static_cast<Eigen::Index>(i)) = full(free[i]);
  Eigen::LevenbergMarquardt<GravityFunctor> lm(fit);
  lm.parameters.maxfev = 2000;
  lm.parameters.xtol = 1e-12;
  lm.parameters.ftol = 1e-12;
  const Eigen::LevenbergMarquardtSpace::Status st = lm.minimize(x);
  r.lm_iterations = static_cast<int>(lm.iter);
  if (st == Eigen::LevenbergMarquardtSpace::ImproperInputParameters ||
      st == Eigen::LevenbergMarquardtSpace::TooManyFunctionEvaluation || !x.allFinite())
    return Status::failure(
        "the Levenberg-Marquardt fit did not converge (status " +
        std::to_string(static_cast<int>(st)) +
        "); check that the recording holds still poses of the accelerometer in m/s^2");
  const VecX p_fit = fit.expand(x);
  from_vector(p_fit, r.errors);
  for (int i = 0; i < 3; ++i)
    if (!(r.errors.scale_accel[i] > 0.0))
      return Status::failure(
          "the fit gave a non-positive accelerometer sensitivity; the poses are not consistent");

  // Residuals, and sigma = sigma_res^2 (J^T J)^-1 over the free parameters.
  VecX res(static_cast<Eigen::Index>(poses.size()));
  (void)fit(x, res);
  const double n_poses = static_cast<double>(poses.size());
  r.residual_rms_mps2 = std::sqrt(res.squaredNorm() / n_poses);
  const double dof = n_poses - static_cast<double>(free.size());
  // Noise of the residual predicted by the sample scatter of each mean (along gravity).
  double noise_var = 0.0;
  for (const auto& p : poses) {
    const Vec3 u = p.accel_mean_sensor_mps2.normalized();
    noise_var += (u.cwiseAbs2().dot(p.accel_std_mps2.cwiseAbs2())) / std::max(1, p.samples);
  }
  noise_var /= n_poses;
  const double rss_var = dof > 0.0 ? res.squaredNorm() / dof : 0.0;
  r.sigma_residual_mps2 = std::sqrt(std::max(rss_var, noise_var));
  MatX Jf(static_cast<Eigen::Index>(poses.size()), static_cast<Eigen::Index>(free.size()));
  (void)fit.df(x, Jf);
  const MatX cov = r.sigma_residual_mps2 * r.sigma_residual_mps2 *
                   (Jf.transpose() * Jf).completeOrthogonalDecomposition().pseudoInverse();
  for (std::size_t i = 0; i < free.size(); ++i) {
    const Eigen::Index k = static_cast<Eigen::Index>(i);
    r.estimated[static_cast<std::size_t>(free[i])] = true;
    r.sigma[static_cast<std::size_t>(free[i])] = std::sqrt(std::max(0.0, cov(k, k)));
  }

  // Gyroscope bias: the sample-weighted mean rate at rest; sigma from the scatter.
  Vec3 sum = Vec3::Zero(), sum2 = Vec3::Zero();
  double n_rate = 0.0;
  for (const auto& p : poses) {
    const double n = static_cast<double>(p.samples);
    sum += n * p.rate_mean_sensor_radps;
    sum2 += n * (p.rate_std_radps.cwiseAbs2() + p.rate_mean_sensor_radps.cwiseAbs2());
    r.rest_samples += p.samples;
    n_rate += n;
  }
  if (n_rate > 0.0) {
    const Vec3 mean = sum / n_rate;
    const Vec3 var = (sum2 / n_rate - mean.cwiseAbs2()).cwiseMax(0.0);
    for (int i = 0; i < 3; ++i) {
      r.errors.bias_rate_radps[i] = mean(i);
      r.estimated[static_cast<std::size_t>(kBiasRateX + i)] = true;
      r.sigma[static_cast<std::size_t>(kBiasRateX + i)] = std::sqrt(var(i) / n_rate);
    }
  }

  for (std::size_t k = 0; k < poses.size(); ++k) {
    PoseInfo info;
    info.pose = poses[k];
    const Vec3 f = corrected_accel(poses[k].accel_mean_sensor_mps2, r.errors);
    info.up_sensor = f.normalized();
    info.face = nearest_face(info.up_sensor, o.face_tolerance_deg, info.is_face);
    info.residual_mps2 = f.norm() - g;
    r.pose_info.push_back(info);
  }
  return r;
}

Result<CalibrationResult> calibrate(const std::vector<ImuSample>& imu,
                                    const CalibrationOptions& o) {
  if (imu.empty()) return Status::failure("the recording has no IMU samples");
  if (!(o.min_static_s > 0.0))
    return Status::failure("min_static_s = " + fmt_g(o.min_static_s) + " must be > 0 (e.g. 1 s)");
  // Pass 1 on the raw samples with loose sigmas; the later ones on corrected samples.
  std::vector<StaticPose> poses =
      find_static_poses(imu, o.coarse_rest, o, o.nominal, o.coarse_edge_trim_s);
  CalibrationOptions partial = o;
  partial.fit_misalignment = false;
  partial.observable_only = true;
  for (const RestDetectorParams* rest : {&o.medium_rest, &o.fine_rest}) {
    Result<CalibrationResult> before = fit_calibration(poses, partial);
    if (!before.ok()) break;
    std::vector<StaticPose> next =
        find_static_poses(imu, *rest, o, before.value().errors, o.edge_trim_s);
    // Keep the tighter detector's poses unless it lost a face or more than one pose.
    if (faces_of(next, o).size() >= faces_of(poses, o).size() && next.size() + 1 >= poses.size())
      poses = next;
  }
  Result<CalibrationResult> r = fit_calibration(poses, o);
  if (!r.ok()) return r;
  double t_sum = 0.0;
  int t_n = 0;
  for (const auto& s : imu)
    if (s.has_temperature && std::isfinite(s.temperature_c)) {
      t_sum += static_cast<double>(s.temperature_c);
      ++t_n;
    }
  r.value().has_temperature = t_n > 0;
  r.value().temperature_c = t_n > 0 ? t_sum / static_cast<double>(t_n) : 0.0;
  return r;
}

}  // namespace jt::calib
