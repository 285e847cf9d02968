#include "jumptrack/core/jump_detector.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Dense>

namespace jt {

namespace {
float valid_or(float v, float fallback) { return std::isfinite(v) && v > 0.0f ? v : fallback; }
float non_negative_or(float v, float fallback) {
  return std::isfinite(v) && v >= 0.0f ? v : fallback;
}
constexpr std::uint32_t kAccelSaturated =
    kFlagSaturatedAccelX | kFlagSaturatedAccelY | kFlagSaturatedAccelZ;
float seconds(std::int64_t ns) { return static_cast<float>(static_cast<double>(ns) * 1e-9); }
std::int64_t nanoseconds(float s) { return static_cast<std::int64_t>(std::llround(s * 1e9)); }
// How far an edge's zero may lie from the last (first) sample above a quarter of the threshold.
constexpr float kMaxEdgeExtrapolation_s = 0.02f;

// Least-squares quadratic e(x) = c0 + c1 x + c2 x^2 (x in s) through the points accumulated by
// add(); all of them, not three, so that the sensor noise (0.1 m/s^2 per sample at 1 kHz) does
// not bend a straight edge into a parabola whose zero lies milliseconds away.
struct QuadraticFit {
  Eigen::Matrix3d normal = Eigen::Matrix3d::Zero();  // sum of p p^T, p = (1, x, x^2)
  Eigen::Vector3d rhs = Eigen::Vector3d::Zero();     // sum of p e
  void add(float x_s, float e) {
    const double x = x_s;
    const Eigen::Vector3d p(1.0, x, x * x);
    normal += p * p.transpose();
    rhs += p * static_cast<double>(e);
  }
  // The zero nearest to x = 0 on the side `sign` (+1: after, -1: before); false if none.
  // straight: the line instead of the quadratic
  bool zero(int sign, float& x_out, bool straight = false) const {
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    if (straight) {
      const auto lu = normal.topLeftCorner<2, 2>().fullPivLu();
      if (!lu.isInvertible()) return false;
      c.head<2>() = lu.solve(rhs.head<2>());
    } else {
      const auto lu = normal.fullPivLu();
      if (!lu.isInvertible()) return false;
      c = lu.solve(rhs);
    }
    double best = 0.0;
    bool found = false;
    auto consider = [&](double x) {
      if (std::isfinite(x) && sign * x > 0.0 && (!found || std::abs(x) < std::abs(best))) {
        best = x;
        found = true;
      }
    };
    if (std::abs(c[2]) * 1e-3 < std::abs(c[1]) * 1e-6) {  // straight: |c2| x^2 << |c1| x at ms
      consider(-c[0] / c[1]);
    } else {
      const double disc = c[1] * c[1] - 4.0 * c[2] * c[0];
      if (disc >= 0.0) {
        const double r = std::sqrt(disc);
        consider((-c[1] + r) / (2.0 * c[2]));
        consider((-c[1] - r) / (2.0 * c[2]));
      }
    }
    x_out = static_cast<float>(best);
    return found;
  }
};

// Interval means (JumpDetectorParams::interval_mean_samples): a force that ramps linearly from
// zero at an instant inside a sample's interval leaves that sample the partial mean
// s u^2 / (2 dt) (u: the ramp's part of the interval) and the next one, wholly on the ramp, its
// midpoint value s (u + dt / 2). Their ratio r fixes u = dt (r + sqrt(r^2 + r)); r >= 1/3
// (u >= dt): the first sample is whole too, returned as -1.
float ramp_fraction(float partial, float full) {
  if (!(full > 0.0f) || !(partial > 0.0f)) return 0.0f;
  const float r = partial / full;
  if (r >= 1.0f / 3.0f) return -1.0f;
  return std::min(1.0f, r + std::sqrt(r * r + r));
}
}  // namespace

JumpDetector::JumpDetector(const JumpDetectorParams& p) {
  const JumpDetectorParams d;
  params_.flight_threshold_mps2 = valid_or(p.flight_threshold_mps2, d.flight_threshold_mps2);
  params_.min_flight_s = valid_or(p.min_flight_s, d.min_flight_s);
  params_.max_flight_s = std::max(valid_or(p.max_flight_s, d.max_flight_s), params_.min_flight_s);
  params_.max_excursion_s = non_negative_or(p.max_excursion_s, d.max_excursion_s);
  params_.max_contact_s = non_negative_or(p.max_contact_s, d.max_contact_s);
  params_.landing_window_s = valid_or(p.landing_window_s, d.landing_window_s);
  params_.interval_mean_samples = p.interval_mean_samples;
  reset();
}

void JumpDetector::reset() {
  state_ = State::kGround;
  ring_head_ = ring_size_ = 0;
  before_size_ = head_size_ = 0;
  for (double& v : floor_sum_) v = 0.0;
  floor_count_ = 0;
  excursion_before_ = excursion_size_ = 0;
  in_excursion_ = false;
  pending_ = JumpDetection();
  previous_landing_ns_ = 0;
  any_landing_ = false;
  count_ = 0;
}

void JumpDetector::start_flight(const Point& p) {
  state_ = State::kFlight;
  before_size_ = ring_size_;  // the ring holds the samples before p (p is pushed after)
  for (int k = 0; k < ring_size_; ++k)
    before_[static_cast<std::size_t>(k)] =
        ring_[static_cast<std::size_t>((ring_head_ - ring_size_ + k + kEdge) % kEdge)];
  head_size_ = 0;
  for (double& v : floor_sum_) v = 0.0;
  floor_count_ = 0;
  in_excursion_ = false;
  excursion_size_ = excursion_before_ = 0;
  pending_ = JumpDetection();
  pending_.last_ground_ns = before_size_ > 0 ? before_[before_size_ - 1].t_ns : p.t_ns;
}

std::int64_t JumpDetector::refine_takeoff() const {
  // S = the samples before the flight, then its first samples.
  std::array<Point, kEdge + kFlightHead> s{};
  int n = 0;
  for (int k = 0; k < before_size_; ++k) s[static_cast<std::size_t>(n++)] = before_[k];
  for (int k = 0; k < head_size_; ++k) s[static_cast<std::size_t>(n++)] = head_[k];
  const int first = before_size_;  // first flight sample
  if (first == 0 || n == 0) return n > 0 ? s[0].t_ns : 0;
  const float level = 0.25f * params_.flight_threshold_mps2;
  // i: the last sample of the falling edge above `level` (the last ground sample at least); the
  // edge ends where it stops falling.
  int i = first - 1;
  for (int k = first; k < n; ++k) {
    const float ek = edge(s[static_cast<std::size_t>(k)]);
    if (!(ek > level) || !(ek < edge(s[static_cast<std::size_t>(k - 1)]))) break;  // floor reached
    i = k;
  }
  const Point& pi = s[static_cast<std::size_t>(i)];
  const float ei = edge(pi);
  // The zero lies within two sample periods, or 20 ms at high rates: a push that ends gently
  // (the force easing off over the last 10 ms) is below `level` for several samples at 1 kHz.
  const int hi = std::min(i + 2, n - 1);
  std::int64_t latest = std::max(s[static_cast<std::size_t>(hi)].t_ns,
                                 pi.t_ns + nanoseconds(kMaxEdgeExtrapolation_s));
  // ... and no later than the first sample after i that reads free fall (within a twentieth of
  // the threshold, as the landing's bound): the sensor was airborne there. A foot's or shank's
  // push peaks one sample before the toes leave at 100 Hz, and the line through the edge's
  // last two samples then lands 10 ms late (docs/jumps.md#every-type-and-mount).
  int free_fall = -1;
  for (int k = i + 1; k < n; ++k) {
    if (edge(s[static_cast<std::size_t>(k)]) <= 0.05f * params_.flight_threshold_mps2) {
      latest = std::min(latest, s[static_cast<std::size_t>(k)].t_ns);
      free_fall = k;
      break;
    }
  }
  // Interval means: the push ended inside the interval of the last sample b before free fall,
  // (t_a, t_b], its ramp down to zero leaving b a partial mean (ramp_fraction, mirrored). When b
  // reads whole, it ended inside the free-fall sample's interval, leaving it a partial mean below
  // the noise, s w^2 / (2 dt) for a ramp of the slope s of a and b's means: w after t_b.
  // Only where free fall follows the edge within two samples (a noisy flight, as a belt's, has
  // none near it: the instants' rule below, with its bounds).
  if (params_.interval_mean_samples && free_fall >= 2 && free_fall <= i + 2) {
    const Point& pa = s[static_cast<std::size_t>(free_fall - 2)];
    const Point& pb = s[static_cast<std::size_t>(free_fall - 1)];
    const Point& pf = s[static_cast<std::size_t>(free_fall)];
    const float ea = edge(pa), eb = edge(pb);
    const float dt_s = seconds(pb.t_ns - pa.t_ns);
    const float u = ramp_fraction(eb, ea);
    if (u >= 0.0f) return pa.t_ns + nanoseconds(u * dt_s);
    if (!(dt_s > 0.0f) || !(ea > eb)) return pb.t_ns;
    const float w_s = std::sqrt(2.0f * dt_s * dt_s * edge(pf) / (ea - eb));
    return std::min(pb.t_ns + nanoseconds(w_s), pf.t_ns);
  }
  // The samples of the last 8 ms of the edge (i - 2 step .. i, step about 4 ms): the quadratic
  // fitted to them meets zero where the push's edge, which steepens towards the take-off, does.
  const float dt0_s = i >= 1 ? seconds(pi.t_ns - s[static_cast<std::size_t>(i - 1)].t_ns) : 0.0f;
  const int step = dt0_s > 0.0f ? std::max(1, static_cast<int>(std::lround(0.004f / dt0_s))) : 1;
  if (i >= 2 * step && edge(s[static_cast<std::size_t>(i - 2 * step)]) > ei) {
    QuadraticFit fit;
    for (int k = i - 2 * step; k <= i; ++k)
      fit.add(seconds(s[static_cast<std::size_t>(k)].t_ns - pi.t_ns),
              edge(s[static_cast<std::size_t>(k)]));
    float x = 0.0f;
    if (fit.zero(+1, x)) return std::clamp(pi.t_ns + nanoseconds(x), pi.t_ns, latest);
  }
  if (i >= 1) {
    const Point& pp = s[static_cast<std::size_t>(i - 1)];
    const float ep = edge(pp);
    const float dt_s = seconds(pi.t_ns - pp.t_ns);
    if (dt_s > 0.0f && ep > ei) {
      const float slope = (ei - ep) / dt_s;  // < 0
      const std::int64_t t = pi.t_ns + nanoseconds(-ei / slope);
      return std::clamp(t, pi.t_ns, latest);
    }
  }
  return pi.t_ns;
}

std::int64_t JumpDetector::refine_landing() const {
  const float level = 0.25f * params_.flight_threshold_mps2;
  auto e = [&](int k) { return edge(excursion_[static_cast<std::size_t>(k)]); };
  auto t = [&](int k) { return excursion_[static_cast<std::size_t>(k)].t_ns; };
  // j: the first sample of the rising edge (above `level`, rising up to the excursion; a dip of
  // sensor noise, a quarter of `level`, does not end a slow edge).
  int j = excursion_before_;
  while (j >= 1 && e(j - 1) > level && e(j - 1) < e(j) + 0.25f * level) --j;
  const float ej = e(j);
  // The last sample before j that still reads free fall (within a twentieth of the threshold: the
  // noise) bounds the touchdown: it came after it. Without one, two periods or 20 ms.
  int f = j - 1;
  while (f >= 0 && e(f) > 0.05f * params_.flight_threshold_mps2) --f;
  const std::int64_t earliest =
      f >= 0 ? std::max(t(f), t(j) - nanoseconds(kMaxEdgeExtrapolation_s))
             : std::min(t(std::max(j - 2, 0)), t(j) - nanoseconds(kMaxEdgeExtrapolation_s));
  // Interval means: the impact began inside the interval of the first sample p after free fall,
  // (t_f, t_p], its ramp from zero leaving p a partial mean and p + 1 a whole one. When p reads
  // whole, it began inside f's interval, leaving f a partial mean below the noise,
  // s u^2 / (2 dt) for a ramp of the slope s of p and p + 1's means: u before t_f.
  // Only where free fall precedes the edge within two samples (else the instants' rule below).
  if (params_.interval_mean_samples && f >= 1 && f >= j - 2 && f + 2 < excursion_size_) {
    const int p = f + 1;
    const float dt_s = seconds(t(p) - t(f));
    const float u = ramp_fraction(e(p), e(p + 1));
    if (u >= 0.0f) return t(p) - nanoseconds(u * dt_s);
    if (!(dt_s > 0.0f) || !(e(p + 1) > e(p))) return t(f);
    const float u_s = std::sqrt(2.0f * dt_s * dt_s * e(f) / (e(p + 1) - e(p)));
    return std::max(t(f) - nanoseconds(u_s), t(f - 1));
  }
  // The samples of the first 8 ms of the edge (j .. j + 2 step, step about 4 ms) while it still
  // rises: the quadratic fitted to them meets zero where a soft contact's force starts (it rises
  // from zero with a slope that changes: the line through two samples puts it early or late).
  const float dt0_s = j + 1 < excursion_size_ ? seconds(t(j + 1) - t(j)) : 0.0f;
  const int step = dt0_s > 0.0f ? std::max(1, static_cast<int>(std::lround(0.004f / dt0_s))) : 1;
  if (j + 2 * step < excursion_size_ && e(j + 2 * step) > e(j + step) && e(j + step) > ej) {
    QuadraticFit fit;
    for (int k = j; k <= j + 2 * step; ++k) fit.add(seconds(t(k) - t(j)), e(k));
    float x = 0.0f;
    // With 5+ samples in those 8 ms (>= 375 Hz) the line: a contact's force starts straight
    // (a spring's half sine) for its first sixth, and the curvature of a quadratic fitted to
    // noisy samples moves the zero by milliseconds; with three (100 Hz) they span 20 ms, past the
    // straight start, and the quadratic follows the bend.
    if (fit.zero(-1, x, step >= 2)) return std::clamp(t(j) + nanoseconds(x), earliest, t(j));
  }
  auto through = [&](int a, int b) -> std::int64_t {
    const float dt_s = seconds(t(b) - t(a));
    if (!(dt_s > 0.0f) || !(e(b) > e(a))) return -1;
    const float slope = (e(b) - e(a)) / dt_s;
    return std::clamp(t(j) - nanoseconds(ej / slope), earliest, t(j));
  };
  if (j + 1 < excursion_size_) {
    const std::int64_t tl = through(j, j + 1);
    if (tl >= 0) return tl;
  }
  if (j >= 1) {
    const std::int64_t tl = through(j - 1, j);
    if (tl >= 0) return tl;
  }
  return t(j);
}

float JumpDetector::edge(const Point& p) const {
  const float x = p.a[0] - floor_[0], y = p.a[1] - floor_[1], z = p.a[2] - floor_[2];
  return std::sqrt(x * x + y * y + z * z);
}

bool JumpDetector::land() {
  // The mean specific force in flight, then again without the take-off edge's samples (the
  // first flight samples still well above it), which would pull it towards the push.
  const double n = static_cast<double>(floor_count_);
  for (int i = 0; i < 3; ++i)
    floor_[i] = floor_count_ > 0 ? static_cast<float>(floor_sum_[i] / n) : 0.0f;
  double sum[3] = {floor_sum_[0], floor_sum_[1], floor_sum_[2]};
  std::uint32_t count = floor_count_;
  for (int k = 0; k < head_size_; ++k) {
    const Point& p = head_[static_cast<std::size_t>(k)];
    if (p.f >= params_.flight_threshold_mps2 || edge(p) <= 0.1f * params_.flight_threshold_mps2)
      continue;
    for (int i = 0; i < 3; ++i) sum[i] -= static_cast<double>(p.a[i]);
    --count;
  }
  if (count > 0)
    for (int i = 0; i < 3; ++i) floor_[i] = static_cast<float>(sum[i] / static_cast<double>(count));
  pending_.floor_mps2 =
      std::sqrt(floor_[0] * floor_[0] + floor_[1] * floor_[1] + floor_[2] * floor_[2]);
  pending_.first_ground_ns = excursion_[static_cast<std::size_t>(excursion_before_)].t_ns;
  pending_.takeoff_ns = refine_takeoff();
  pending_.landing_ns = refine_landing();
  pending_.flight_time_s = seconds(pending_.landing_ns - pending_.takeoff_ns);
  if (pending_.flight_time_s < params_.min_flight_s ||
      pending_.flight_time_s > params_.max_flight_s)
    return false;
  const int first = before_size_;
  pending_.sample_period_s =
      first >= 1 && head_size_ >= 1 ? seconds(head_[0].t_ns - before_[first - 1].t_ns) : 0.0f;
  pending_.after_contact =
      any_landing_ && seconds(pending_.takeoff_ns - previous_landing_ns_) < params_.max_contact_s;
  pending_.contact_time_s =
      pending_.after_contact ? seconds(pending_.takeoff_ns - previous_landing_ns_) : 0.0f;
  any_landing_ = true;
  previous_landing_ns_ = pending_.landing_ns;
  return true;
}

void JumpDetector::emit(JumpDetection& out) {
  pending_.index = count_++;
  out = pending_;
  state_ = State::kGround;
}

bool JumpDetector::update(std::int64_t time_ns, const float a[3], std::uint32_t flags,
                          JumpDetection& out) {
  const float f = std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
  if (!std::isfinite(f)) return false;  // a broken sample is no evidence either way
  const Point p{time_ns, {a[0], a[1], a[2]}, f};
  const float thr = params_.flight_threshold_mps2;
  bool reported = false;
  if (state_ == State::kLanding) {
    const bool window_closed = seconds(time_ns - pending_.landing_ns) >= params_.landing_window_s;
    if (window_closed || f < thr) {  // f < thr: the next flight begins (a hop)
      emit(out);
      reported = true;
    } else {
      if (f > pending_.peak_landing_mps2) {
        pending_.peak_landing_mps2 = f;
        pending_.peak_ns = time_ns;
      }
      pending_.landing_saturated = pending_.landing_saturated || (flags & kAccelSaturated) != 0;
    }
  }
  if (state_ == State::kGround) {
    if (f < thr) start_flight(p);
  } else if (state_ == State::kFlight) {
    if (f < thr) {
      in_excursion_ = false;
    } else if (!in_excursion_) {
      in_excursion_ = true;  // keep the samples before it for the landing edge
      excursion_before_ = ring_size_;
      for (int k = 0; k < ring_size_; ++k)
        excursion_[static_cast<std::size_t>(k)] =
            ring_[static_cast<std::size_t>((ring_head_ - ring_size_ + k + kEdge) % kEdge)];
      excursion_[static_cast<std::size_t>(ring_size_)] = p;
      excursion_size_ = ring_size_ + 1;
      pending_.peak_landing_mps2 = f;
      pending_.peak_ns = time_ns;
      pending_.landing_saturated = (flags & kAccelSaturated) != 0;
    } else {
      if (excursion_size_ < kEdge + kExcursionHead)
        excursion_[static_cast<std::size_t>(excursion_size_++)] = p;
      if (f > pending_.peak_landing_mps2) {
        pending_.peak_landing_mps2 = f;
        pending_.peak_ns = time_ns;
      }
      pending_.landing_saturated = pending_.landing_saturated || (flags & kAccelSaturated) != 0;
    }
  }
  if (state_ == State::kFlight) {
    if (f < thr) {
      for (int i = 0; i < 3; ++i) floor_sum_[i] += static_cast<double>(a[i]);
      ++floor_count_;
    }
    if (head_size_ < kFlightHead) head_[static_cast<std::size_t>(head_size_++)] = p;
    const std::int64_t excursion_ns =
        in_excursion_ ? time_ns - excursion_[static_cast<std::size_t>(excursion_before_)].t_ns : 0;
    if (in_excursion_ && seconds(excursion_ns) >= params_.max_excursion_s) {
      state_ = land() ? State::kLanding : State::kGround;
    } else if (seconds(time_ns - pending_.last_ground_ns) > params_.max_flight_s) {
      state_ = State::kGround;  // free fall this long: a dropped sensor, not a jump
    }
  }
  if (state_ == State::kLanding && !reported &&
      seconds(time_ns - pending_.landing_ns) >= params_.landing_window_s) {
    emit(out);
    reported = true;
  }
  ring_[static_cast<std::size_t>(ring_head_)] = p;
  ring_head_ = (ring_head_ + 1) % kEdge;
  ring_size_ = std::min(ring_size_ + 1, kEdge);
  return reported;
}

bool JumpDetector::finish(JumpDetection& out) {
  if (state_ != State::kLanding) return false;
  emit(out);
  return true;
}

}  // namespace jt
