#include "jumptrack/host_sim/simulator.hpp"
#include "jumptrack/core/constants.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <sstream>

namespace jt::sim {

namespace {
// The sample as the mean of the specific force and the rate over (t0, t1]: the midpoint rule on
// sub-intervals of at most 0.25 ms (a take-off's kink is then off by < 0.25 ms of its step).
ImuReading measure_interval_mean(ImuModel& model, const Motion& motion, double t0, double t1,
                                 double gravity_mps2) {
  const int m = std::clamp(static_cast<int>(std::ceil((t1 - t0) / 0.25e-3)), 1, 4096);
  Vec3d force = Vec3d::Zero(), rate = Vec3d::Zero();
  for (int j = 0; j < m; ++j) {
    const MotionState s = motion.evaluate(t0 + (t1 - t0) * (j + 0.5) / m);
    force += specific_force_sensor(s, gravity_mps2);
    rate += s.rate_sensor_radps;
  }
  return model.measure(force / m, rate / m, t1 - t0);
}

// Sub-streams of the user seed (the IMU model derives its own two from the seed as well).
constexpr std::uint64_t kStreamErrors = 1;
constexpr std::uint64_t kStreamDrops = 3;
constexpr std::uint64_t kStreamJitter = 4;
constexpr std::uint64_t kStreamMotion = 5;  // the jump's sway phases

// About 9 GB of output; a run this long is better split.
constexpr long long kMaxSamples = 50'000'000;

std::string fmt(double x) {
  std::ostringstream s;
  s << x;
  return s.str();
}

std::string joined(const std::vector<std::string>& names) {
  std::string out;
  for (const std::string& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

Status check(bool good, const std::string& what) {
  return good ? Status::success() : Status::failure(what);
}

bool finite_nonneg(double x) { return std::isfinite(x) && x >= 0.0; }

}  // namespace

Result<std::unique_ptr<Motion>> make_motion(const SimOptions& o) {
  if (o.motion == "cube") return make_cube_motion(o.cube);
  if (o.motion == "jump") {
    JumpOptions j = o.jump;
    j.seed = derive_seed(o.seed, kStreamMotion);
    return make_jump_motion(j, o.gravity_mps2);
  }
  if (o.motion == "static") return make_static_motion(o.still);
  return Status::failure("unknown motion \"" + o.motion +
                         "\"; valid motions: " + joined(motion_names()));
}

Result<ImuModelConfig> make_imu_config(const SimOptions& o, const SensorProfile& profile) {
  const ImuErrorOptions& e = o.imu;
  for (const Status& s : {
           check(finite_nonneg(e.noise_scale),
                 "imu.noise_scale = " + fmt(e.noise_scale) + " must be >= 0"),
           check(finite_nonneg(e.misalignment_sigma_rad) && e.misalignment_sigma_rad <= 0.1,
                 "imu.misalignment_sigma_rad = " + fmt(e.misalignment_sigma_rad) +
                     " must be in [0, 0.1] (small angles)"),
           check(finite_nonneg(e.accel_bias_walk_mps2_per_sqrts),
                 "imu.accel_bias_walk_mps2_per_sqrts must be >= 0"),
           check(finite_nonneg(e.gyro_bias_walk_radps_per_sqrts),
                 "imu.gyro_bias_walk_radps_per_sqrts must be >= 0"),
           check(finite_nonneg(e.accel_range_g) && e.accel_range_g <= 1000.0,
                 "imu.accel_range_g = " + fmt(e.accel_range_g) +
                     " must be in (0, 1000] (0 = the profile's)"),
           check(finite_nonneg(e.gyro_range_dps) && e.gyro_range_dps <= 1e5,
                 "imu.gyro_range_dps = " + fmt(e.gyro_range_dps) +
                     " must be in (0, 1e5] (0 = the profile's)"),
       }) {
    if (!s.ok()) return Status(s);
  }
  auto sigmas_ok = [](const std::optional<std::array<double, 3>>& s) {
    if (!s) return true;
    for (double x : *s) {
      if (!finite_nonneg(x)) return false;
    }
    return true;
  };
  if (!sigmas_ok(e.accel_noise_sigma_mps2) || !sigmas_ok(e.gyro_noise_sigma_radps)) {
    return Status::failure("imu noise sigmas must be finite and >= 0");
  }

  ImuModelConfig c;
  c.gravity_mps2 = o.gravity_mps2;
  if (e.errors) {
    c.errors = *e.errors;
  } else if (e.random_errors) {
    Rng rng(derive_seed(o.seed, kStreamErrors));
    c.errors = draw_sensor_errors(profile, e.misalignment_sigma_rad, rng);
  }
  const std::array<double, 3> sa = e.accel_noise_sigma_mps2
                                       ? *e.accel_noise_sigma_mps2
                                       : accel_noise_sigma_mps2(profile, o.rate_hz);
  const std::array<double, 3> sg = e.gyro_noise_sigma_radps
                                       ? *e.gyro_noise_sigma_radps
                                       : gyro_noise_sigma_radps(profile, o.rate_hz);
  for (std::size_t i = 0; i < 3; ++i) {
    c.accel_noise_sigma_mps2[i] = e.noise_scale * sa[i];
    c.gyro_noise_sigma_radps[i] = e.noise_scale * sg[i];
  }
  c.accel_bias_walk_mps2_per_sqrts = e.accel_bias_walk_mps2_per_sqrts;
  c.gyro_bias_walk_radps_per_sqrts = e.gyro_bias_walk_radps_per_sqrts;
  c.accel_full_scale_mps2 =
      (e.accel_range_g > 0.0 ? e.accel_range_g : profile.accel_range_g) * kStandardGravity_mps2;
  c.gyro_full_scale_radps =
      (e.gyro_range_dps > 0.0 ? e.gyro_range_dps : profile.gyro_range_dps) * kDegToRad;
  c.adc_bits = profile.adc_bits;
  c.quantize = e.quantize;
  c.saturate = e.saturate;
  return c;
}

struct Simulation::State {
  State(const SimOptions& o, const ImuModelConfig& config)
      : options(o),
        model(config, o.seed),
        drop_rng(derive_seed(o.seed, kStreamDrops)),
        jitter_rng(derive_seed(o.seed, kStreamJitter)) {}
  SimOptions options;
  ImuModel model;
  Rng drop_rng, jitter_rng;
  bool walking = false;
  long long n = 0;
  SimResult r;
  std::atomic<std::size_t> ready{0};
  std::atomic<bool> done{false}, cancel{false};
};

Simulation::Simulation(std::unique_ptr<State> state) : s_(std::move(state)) {}
Simulation::~Simulation() = default;

Result<std::unique_ptr<Simulation>> Simulation::create(const SimOptions& o) {
  for (const Status& s : {
           check(std::isfinite(o.rate_hz) && o.rate_hz >= 1.0 && o.rate_hz <= 1e5,
                 "rate_hz = " + fmt(o.rate_hz) + " is out of range; expected 1 to 100000"),
           check(finite_nonneg(o.duration_s) && o.duration_s <= 1e6,
                 "duration_s = " + fmt(o.duration_s) +
                     " is out of range; expected 0 (natural length) to 1e6"),
           check(std::isfinite(o.gravity_mps2) && o.gravity_mps2 >= 1.0 && o.gravity_mps2 <= 30.0,
                 "gravity_mps2 = " + fmt(o.gravity_mps2) + " is out of range; expected 1 to 30"),
           check(finite_nonneg(o.timestamp_jitter_s) && o.timestamp_jitter_s <= 1.0,
                 "timestamp_jitter_s = " + fmt(o.timestamp_jitter_s) + " must be in [0, 1]"),
           check(finite_nonneg(o.drop_probability) && o.drop_probability < 1.0,
                 "drop_probability = " + fmt(o.drop_probability) + " must be in [0, 1)"),
       }) {
    if (!s.ok()) return Status(s);
  }
  Result<SensorProfile> profile = find_sensor_profile(o.sensor);
  if (!profile.ok()) return Status(profile);
  Result<std::unique_ptr<Motion>> motion = make_motion(o);
  if (!motion.ok()) return Status(motion);
  Result<ImuModelConfig> config = make_imu_config(o, profile.value());
  if (!config.ok()) return Status(config);

  const double duration = o.duration_s > 0.0 ? o.duration_s : motion.value()->duration_s();
  const long long n = std::max(1LL, std::llround(duration * o.rate_hz));
  if (n > kMaxSamples) {
    return Status::failure("duration_s * rate_hz = " + std::to_string(n) + " samples, more than " +
                           std::to_string(kMaxSamples) + "; shorten duration_s or lower rate_hz");
  }
  auto st = std::make_unique<State>(o, config.value());
  SimResult& r = st->r;
  r.profile = profile.value();
  r.imu_config = config.value();
  r.errors = config.value().errors;
  r.gravity_mps2 = o.gravity_mps2;
  r.rate_hz = o.rate_hz;
  r.motion = std::shared_ptr<const Motion>(std::move(motion.value()));
  r.jumps = r.motion->jumps();
  for (const JumpEvent& j : r.jumps) r.jump_heights_m.push_back(j.apex_height_m);
  r.accel_lsb_mps2 = st->model.accel_lsb_mps2();
  r.gyro_lsb_radps = st->model.gyro_lsb_radps();
  st->walking = config.value().accel_bias_walk_mps2_per_sqrts > 0.0 ||
                config.value().gyro_bias_walk_radps_per_sqrts > 0.0;
  st->n = n;
  // Every sample's room now: run() never reallocates, so imu() and truth() stay valid while a
  // reader on another thread follows ready().
  const std::size_t expected = static_cast<std::size_t>(n);
  r.imu.reserve(expected);
  r.truth.reserve(expected);
  if (st->walking) r.bias_history.reserve(expected);
  return std::unique_ptr<Simulation>(new Simulation(std::move(st)));
}

void Simulation::run() {
  State& st = *s_;
  const SimOptions& o = st.options;
  SimResult& r = st.r;
  double t_prev = 0.0;
  bool gap = false;
  std::int64_t last_stamp = -1;  // stamps start at >= 0 and strictly increase
  for (long long k = 0; k < st.n; ++k) {
    // Published in steps: a reader waits on the atomic, not on every sample's store.
    if ((k & 1023) == 0) {
      st.ready.store(r.imu.size(), std::memory_order_release);
      if (st.cancel.load(std::memory_order_relaxed)) break;
    }
    const std::int64_t t_ns = std::llround(static_cast<double>(k) * 1e9 / o.rate_hz);
    const double t = static_cast<double>(t_ns) * 1e-9;
    const MotionState state = r.motion->evaluate(t);
    const double dt_s = k == 0 ? 0.0 : t - t_prev;
    const ImuReading reading =
        o.interval_mean && k > 0
            ? measure_interval_mean(st.model, *r.motion, t_prev, t, o.gravity_mps2)
            : st.model.measure(state, dt_s);
    t_prev = t;
    // Both streams advance for every sample, dropped or not.
    const double jitter_s = o.timestamp_jitter_s * st.jitter_rng.normal();
    const bool dropped = k > 0 && st.drop_rng.uniform() < o.drop_probability;
    if (dropped) {
      gap = true;
      ++r.dropped_samples;
      continue;
    }

    jt::ImuSample s;
    std::int64_t stamp = t_ns + std::llround(jitter_s * 1e9);
    if (stamp <= last_stamp) stamp = last_stamp + 1;
    last_stamp = stamp;
    s.time_ns = stamp;
    for (int i = 0; i < 3; ++i) {
      s.accel_sensor_mps2[i] = static_cast<float>(reading.accel_sensor_mps2[i]);
      s.rate_sensor_radps[i] = static_cast<float>(reading.rate_sensor_radps[i]);
    }
    s.temperature_c = static_cast<float>(o.temperature_c);
    s.has_temperature = true;
    s.flags = reading.flags | (gap ? static_cast<std::uint32_t>(jt::kFlagGapBefore) : 0u);
    gap = false;
    r.imu.push_back(s);
    r.truth.push_back(to_truth_sample(state, t_ns));
    if (st.walking) {
      BiasSample b;
      const jt::SensorErrors& now = st.model.current_errors();
      for (int i = 0; i < 3; ++i) {
        b.bias_accel_mps2[i] = now.bias_accel_mps2[i];
        b.bias_rate_radps[i] = now.bias_rate_radps[i];
      }
      r.bias_history.push_back(b);
    }
  }
  // A landing is saturated when any accelerometer axis clipped between touchdown and the end.
  constexpr std::uint32_t kAccelSaturated =
      jt::kFlagSaturatedAccelX | jt::kFlagSaturatedAccelY | jt::kFlagSaturatedAccelZ;
  for (JumpEvent& j : r.jumps) {
    for (std::size_t i = 0; i < r.truth.size(); ++i) {
      const double t = static_cast<double>(r.truth[i].time_ns) * 1e-9;
      if (t >= j.touchdown_s && t <= j.end_s && (r.imu[i].flags & kAccelSaturated) != 0u) {
        j.landing_saturated = true;
        break;
      }
    }
  }
  st.ready.store(r.imu.size(), std::memory_order_release);
  st.done.store(true, std::memory_order_release);
}

void Simulation::cancel() { s_->cancel.store(true, std::memory_order_relaxed); }
std::size_t Simulation::ready() const { return s_->ready.load(std::memory_order_acquire); }
bool Simulation::done() const { return s_->done.load(std::memory_order_acquire); }
const jt::ImuSample* Simulation::imu() const { return s_->r.imu.data(); }
const jt::TruthSample* Simulation::truth() const { return s_->r.truth.data(); }
const SimResult& Simulation::result() const { return s_->r; }
SimResult Simulation::take() { return std::move(s_->r); }

Result<SimResult> simulate(const SimOptions& o) {
  auto sim = Simulation::create(o);
  if (!sim.ok()) return Status(sim);
  sim.value()->run();
  return sim.value()->take();
}

}  // namespace jt::sim
