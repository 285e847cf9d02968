#include "jumptrack/analysis/jump_metrics.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "jumptrack/analysis/json.hpp"
#include "jumptrack/core/state.hpp"
#include "jumptrack/recording/schema.hpp"

namespace jt::app {

namespace {
constexpr int kPosX = jt::state::kPos.offset;
constexpr int kPosZ = jt::state::kPos.offset + 2;
constexpr int kVelZ = jt::state::kVel.offset + 2;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double added_sigma(double var_to, double var_from) {
  return std::sqrt(std::max(0.0, var_to - var_from));
}
/// The error of a refined edge beyond the sampling: the push's edge is not a straight line, and the
/// detector's take-off lands up to 2.3 ms off at 1000 Hz on the simulator (docs/jumps.md).
constexpr double kEdgeShape_s = 0.001;
/// 1 sigma of one refined instant (take-off or landing).
double edge_sigma_s(double period_s) {
  return std::sqrt(period_s * period_s / 12.0 + kEdgeShape_s * kEdgeShape_s);
}

double seconds(std::int64_t t_ns, std::int64_t t0_ns) {
  return static_cast<double>(t_ns - t0_ns) * 1e-9;
}

/// The row index at or after t_ns (rows.size() when none).
std::size_t index_at(const std::vector<rec::EstimateRow>& rows, std::int64_t t_ns) {
  return static_cast<std::size_t>(
      std::lower_bound(rows.begin(), rows.end(), t_ns,
                       [](const rec::EstimateRow& r, std::int64_t t) { return r.time_ns < t; }) -
      rows.begin());
}

/// State (or variance) i at t_ns, linear between the rows around it.
double interpolate(const std::vector<rec::EstimateRow>& rows, std::int64_t t_ns, int i,
                   bool variance) {
  if (rows.empty()) return kNaN;
  const std::size_t k = index_at(rows, t_ns);
  auto get = [&](std::size_t j) { return variance ? rows[j].var[i] : rows[j].state[i]; };
  if (k == 0) return get(0);
  if (k >= rows.size()) return get(rows.size() - 1);
  const double t0 = static_cast<double>(rows[k - 1].time_ns),
               t1 = static_cast<double>(rows[k].time_ns);
  const double w = t1 > t0 ? (static_cast<double>(t_ns) - t0) / (t1 - t0) : 1.0;
  return get(k - 1) + w * (get(k) - get(k - 1));
}

void set_kind(rec::JumpRow& j, const JumpDetection& d, const rec::JumpRow* previous,
              const JumpMetricOptions& o) {
  // A fall needs a take-off velocity the estimate vouches for (sigma below 0.25 m/s): a diverged
  // filter must not turn a jump into a fall (a jump's flight-time height needs no estimate).
  const bool trusted = std::isfinite(j.takeoff_velocity_mps) &&
                       std::isfinite(j.sigma_takeoff_velocity_mps) &&
                       j.sigma_takeoff_velocity_mps < 0.25;
  if (trusted && j.takeoff_velocity_mps < o.fall_velocity_mps) {
    j.kind = "fall";
  } else if (d.after_contact) {
    j.kind = previous && previous->kind == "fall" ? "drop_jump" : "hop";
  } else {
    j.kind = "cmj";
  }
}

/// Flight time, its height, landing peak, contact and RSI: the detector's part.
void timing_metrics(rec::JumpRow& j, const JumpDetection& d, const JumpMetricOptions& o) {
  const double g = o.gravity_mps2;
  const double period_s = d.sample_period_s > 0.0f ? static_cast<double>(d.sample_period_s) : 0.0;
  // Each edge is placed within about one sample period (a uniform error over one period:
  // dt/sqrt(12)) and no better than the edge's shape allows (kEdgeShape_s); two independent edges.
  const double sigma_interval_s = std::sqrt(2.0) * edge_sigma_s(period_s);
  j.takeoff_ns = d.takeoff_ns;
  j.landing_ns = d.landing_ns;
  j.flight_time_s = static_cast<double>(d.landing_ns - d.takeoff_ns) * 1e-9;
  j.sigma_flight_time_s = sigma_interval_s;
  j.height_flight_m = g * j.flight_time_s * j.flight_time_s / 8.0;
  j.sigma_height_flight_m = g * j.flight_time_s / 4.0 * sigma_interval_s;
  j.peak_landing_accel_mps2 = static_cast<double>(d.peak_landing_mps2);
  // The sampled peak is a lower bound of the true one (the samples straddle it); no sigma.
  j.sigma_peak_landing_accel_mps2 = kNaN;
  j.landing_saturated = d.landing_saturated;
  if (d.after_contact) {
    j.contact_time_s = static_cast<double>(d.contact_time_s);
    j.sigma_contact_time_s = sigma_interval_s;
  }
}

/// Contact time and RSI apply to hops and drop jumps; falls have no jump height.
void finish_kind(rec::JumpRow& j) {
  if (j.kind == "fall") {
    j.height_flight_m = j.sigma_height_flight_m = kNaN;
    j.height_velocity_m = j.sigma_height_velocity_m = kNaN;
    j.apex_rise_m = j.sigma_apex_rise_m = kNaN;
  }
  if (j.kind != "hop" && j.kind != "drop_jump") {
    j.contact_time_s = j.sigma_contact_time_s = kNaN;
    j.rsi = j.sigma_rsi = kNaN;
    return;
  }
  if (std::isfinite(j.contact_time_s) && j.contact_time_s > 0.0) {
    j.rsi = j.height_flight_m / j.contact_time_s;
    const double rh = j.sigma_height_flight_m / j.height_flight_m;
    const double rc = j.sigma_contact_time_s / j.contact_time_s;
    j.sigma_rsi = std::abs(j.rsi) * std::sqrt(rh * rh + rc * rc);
  }
}
}  // namespace

rec::JumpRow quick_jump(const JumpDetection& d, double v_to, double sigma_v,
                        const rec::JumpRow* previous, const JumpMetricOptions& o, bool held_squat) {
  rec::JumpRow j;
  j.jump_id = static_cast<std::int64_t>(d.index);
  timing_metrics(j, d, o);
  j.start_ns = j.lowest_ns = d.takeoff_ns;
  j.end_ns = d.landing_ns;
  if (std::isfinite(v_to)) {
    j.takeoff_velocity_mps = v_to;
    j.sigma_takeoff_velocity_mps = sigma_v;
    j.height_velocity_m = v_to * v_to / (2.0 * o.gravity_mps2);
    j.sigma_height_velocity_m = std::abs(v_to) * sigma_v / o.gravity_mps2;
  }
  j.smoothed = false;
  set_kind(j, d, previous, o);
  if (held_squat && j.kind == "cmj") j.kind = "squat_jump";
  finish_kind(j);
  return j;
}

rec::JumpRow measure_jump(const JumpDetection& d, const std::vector<rec::EstimateRow>& rows,
                          bool smoothed, const rec::JumpRow* previous, const JumpMetricOptions& o) {
  rec::JumpRow j;
  j.jump_id = static_cast<std::int64_t>(d.index);
  j.smoothed = smoothed;
  timing_metrics(j, d, o);
  j.start_ns = j.lowest_ns = d.takeoff_ns;
  j.end_ns = d.landing_ns;
  if (rows.size() < 2) {
    set_kind(j, d, previous, o);
    finish_kind(j);
    return j;
  }
  const double g = o.gravity_mps2;
  const double period_s = static_cast<double>(d.sample_period_s);
  const std::int64_t to = d.takeoff_ns, land = d.landing_ns;

  // Take-off velocity: the ballistic parabola z(t) = z_to + v_to u - g u^2 / 2 (u = t - t_to)
  // fitted to the flight's heights (its middle 80 %: the edges carry the estimate's lag at the
  // jerks of take-off and landing); least squares of z + g u^2 / 2 on u. This is the impulse-
  // momentum method too: the estimate integrated the acceleration from the last rest, and read
  // in flight, where the acceleration is constant, the quadrature's error is only the right
  // sum's g dt / 2 (below), not the trapezoids' dt^2 / 12 term of the push's jerk at take-off
  // (which put 100 Hz take-offs 1 cm of height low, docs/jumps.md#metrics). For every jump, from
  // standing or after a contact. Too few rows: the vertical velocity at the take-off instant.
  const double flight_s = j.flight_time_s;
  const std::int64_t fit_from = to + static_cast<std::int64_t>(0.1 * flight_s * 1e9);
  const std::int64_t fit_to = land - static_cast<std::int64_t>(0.1 * flight_s * 1e9);
  double su = 0.0, sy = 0.0, suu = 0.0, suy = 0.0, syy = 0.0;
  std::size_t n = 0;
  for (std::size_t k = index_at(rows, fit_from); k < rows.size() && rows[k].time_ns <= fit_to;
       ++k) {
    const double u = static_cast<double>(rows[k].time_ns - to) * 1e-9;
    const double y = rows[k].state[kPosZ] + 0.5 * g * u * u;
    su += u;
    sy += y;
    suu += u * u;
    suy += u * y;
    syy += y * y;
    ++n;
  }
  double v_to = 0.0, var_v = 0.0;
  const double nn = static_cast<double>(n);
  const double spread = suu - su * su / std::max(nn, 1.0);  // sum of (u - mean u)^2
  if (n >= 3 && spread > 0.0) {
    const double slope = (suy - su * sy / nn) / spread;
    // The model's velocity integrates each interval with the acceleration at its end (Q puts
    // a_g's walk into v with gain dt: v_k+1 = v_k + dt a_k+1, in the filtered and the smoothed
    // estimate alike), a right Riemann sum of the sampled accelerations. Against the trapezoids
    // it is off by (a_k - a_0) dt / 2, a_0 the acceleration where the velocity was anchored
    // (standing: 0). In free fall that is -g dt / 2 at every sample, whatever came between
    // (the sum telescopes): 5 cm/s at 100 Hz, 1.2 cm of height at 2.4 m/s
    // (docs/jumps.md#metrics). The heights' slope in flight carries the same offset.
    v_to = slope + (o.right_sum ? 0.5 * g * period_s : 0.0);
    // sigma: the regression's standard error (residual scatter) and the estimate's own velocity
    // variance at the take-off (how well the integration from the last rest knows v)
    const double sse = std::max(0.0, (syy - sy * sy / nn) - slope * slope * spread);
    var_v = sse / (nn - 2.0) / spread + interpolate(rows, to, kVelZ, true);
  } else {
    v_to = interpolate(rows, to, kVelZ, false);
    var_v = interpolate(rows, to, kVelZ, true);
  }
  // a take-off placed dt late reads the line g dt lower: sigma of the instant, period/sqrt(12)
  const double sigma_to_s = edge_sigma_s(period_s);
  const double sigma_v = std::sqrt(std::max(0.0, var_v) + g * g * sigma_to_s * sigma_to_s);
  j.takeoff_velocity_mps = v_to;
  j.sigma_takeoff_velocity_mps = sigma_v;
  j.height_velocity_m = v_to * v_to / (2.0 * g);
  j.sigma_height_velocity_m = std::abs(v_to) * sigma_v / g;
  set_kind(j, d, previous, o);

  // Lowest point before the take-off: after the previous landing when this is a rebound.
  std::int64_t search_from = rows.front().time_ns;
  if (d.after_contact)
    search_from = std::max(search_from, to - static_cast<std::int64_t>(d.contact_time_s * 1e9));
  const std::size_t i_to = std::min(index_at(rows, to), rows.size() - 1);
  std::size_t i_low = index_at(rows, search_from);
  for (std::size_t k = i_low; k <= i_to; ++k)
    if (rows[k].state[kPosZ] < rows[i_low].state[kPosZ]) i_low = k;
  // Start: standing before it (|v_z| below quiet_speed_mps), or the previous touchdown.
  std::size_t i_start = i_low;
  if (d.after_contact) {
    i_start = index_at(rows, search_from);
  } else {
    // back from the fastest descent to the countermovement to the last quiet row before it
    std::size_t i_desc = i_low;
    for (std::size_t k = index_at(rows, search_from); k < i_low; ++k)
      if (rows[k].state[kVelZ] < rows[i_desc].state[kVelZ]) i_desc = k;
    i_start = i_desc;
    while (i_start > 0 && std::abs(rows[i_start].state[kVelZ]) >= o.quiet_speed_mps) --i_start;
  }
  i_start = std::min(i_start, i_low);
  j.start_ns = rows[i_start].time_ns;
  j.lowest_ns = rows[i_low].time_ns;
  // Reference height: the mean over standing_s before the start (after a contact: the height at
  // the previous touchdown, the body about as extended as when standing).
  // After a contact the reference is the height at the previous touchdown instant itself (the
  // first row after it is up to one sample period of a 2-3 m/s descent lower: 2 cm at 128 Hz).
  // The touchdown's height less the right sum's height offset there, (dt / 2) v (the velocity
  // offset above, integrated: zero where v is, at the apex, the lowest point and standing; at a
  // 2.5 m/s touchdown 1.2 cm at 100 Hz).
  const double half_step_s = o.right_sum ? 0.5 * period_s : 0.0;
  double z_ref = d.after_contact ? interpolate(rows, search_from, kPosZ, false) -
                                       half_step_s * interpolate(rows, search_from, kVelZ, false)
                                 : rows[i_start].state[kPosZ];
  double var_ref = rows[i_start].var[kPosZ];
  // After a contact in a bout, the bout's standing height carried through it: the previous
  // jump's apex height less its apex rise. A foot lands heel-up and a shank tilted, several cm
  // above where they stood, so the touchdown height is only the fallback (no previous apex).
  if (d.after_contact && previous != nullptr && std::isfinite(previous->apex_rise_m)) {
    std::size_t i_prev = rows.size();
    for (std::size_t k = index_at(rows, previous->takeoff_ns);
         k < rows.size() && rows[k].time_ns <= previous->landing_ns; ++k)
      if (i_prev == rows.size() || rows[k].state[kPosZ] > rows[i_prev].state[kPosZ]) i_prev = k;
    if (i_prev < rows.size()) {
      z_ref = rows[i_prev].state[kPosZ] - previous->apex_rise_m;
      var_ref = rows[i_prev].var[kPosZ];
    }
  }
  if (!d.after_contact) {
    const std::int64_t from = j.start_ns - static_cast<std::int64_t>(o.standing_s * 1e9);
    double sum = 0.0;
    std::size_t m = 0;
    for (std::size_t k = index_at(rows, from); k <= i_start; ++k, ++m) sum += rows[k].state[kPosZ];
    if (m > 0) z_ref = sum / static_cast<double>(m);
  }
  j.countermovement_depth_m = z_ref - rows[i_low].state[kPosZ];
  j.sigma_countermovement_depth_m = added_sigma(rows[i_low].var[kPosZ], var_ref);
  // A squat jump pushes from a held squat: the last quiet stretch (|v_z| below quiet_speed_mps)
  // before the push lasts squat_hold_s or more and lies below standing by kSquatMinDepth_m. A
  // countermovement jump's last quiet rows are its standing, or the instant its dip turns.
  if (j.kind == "cmj" && o.squat_hold_s > 0.0) {
    std::size_t i_push = i_to;  // back through the push to the last quiet row
    while (i_push > 0 && std::abs(rows[i_push].state[kVelZ]) >= o.quiet_speed_mps) --i_push;
    std::size_t i_hold = i_push;  // back through the quiet stretch
    while (i_hold > 0 && std::abs(rows[i_hold - 1].state[kVelZ]) < o.quiet_speed_mps) --i_hold;
    const double hold_s = static_cast<double>(rows[i_push].time_ns - rows[i_hold].time_ns) * 1e-9;
    if (std::abs(rows[i_push].state[kVelZ]) < o.quiet_speed_mps && hold_s >= o.squat_hold_s &&
        z_ref - rows[i_push].state[kPosZ] > kSquatMinDepth_m)
      j.kind = "squat_jump";
  }
  // Apex: the highest row in flight.
  std::size_t i_apex = i_to;
  for (std::size_t k = i_to; k < rows.size() && rows[k].time_ns <= land; ++k)
    if (rows[k].state[kPosZ] > rows[i_apex].state[kPosZ]) i_apex = k;
  j.apex_rise_m = rows[i_apex].state[kPosZ] - z_ref;
  j.sigma_apex_rise_m = added_sigma(rows[i_apex].var[kPosZ], var_ref);
  // End: standing again after the landing peak (|v_z| quiet), else the last row.
  std::size_t i_end = index_at(rows, std::max<std::int64_t>(d.peak_ns, land));
  while (i_end + 1 < rows.size() && std::abs(rows[i_end].state[kVelZ]) >= o.quiet_speed_mps)
    ++i_end;
  j.end_ns = rows[std::min(i_end, rows.size() - 1)].time_ns;
  // Horizontal displacement take-off -> landing; sigma projected on its direction.
  double dxy[2], var_xy[2], d2 = 0.0;
  for (int i = 0; i < 2; ++i) {
    dxy[i] = interpolate(rows, land, kPosX + i, false) - interpolate(rows, to, kPosX + i, false);
    var_xy[i] = std::max(
        0.0, interpolate(rows, land, kPosX + i, true) - interpolate(rows, to, kPosX + i, true));
    d2 += dxy[i] * dxy[i];
  }
  j.horizontal_displacement_m = std::sqrt(d2);
  double var_d = 0.0;
  for (int i = 0; i < 2; ++i) {
    const double u = j.horizontal_displacement_m > 0.0 ? dxy[i] / j.horizontal_displacement_m
                                                       : 1.0 / std::sqrt(2.0);
    var_d += u * u * var_xy[i];
  }
  j.sigma_horizontal_displacement_m = std::sqrt(var_d);
  finish_kind(j);
  return j;
}

std::vector<JumpMatch> match_jumps(const std::vector<rec::JumpRow>& detected,
                                   const std::vector<rec::JumpRow>& truth) {
  std::vector<JumpMatch> out;
  std::vector<bool> used(detected.size(), false);
  for (std::size_t t = 0; t < truth.size(); ++t) {
    JumpMatch m{t, -1};
    std::int64_t best = 0;
    for (std::size_t k = 0; k < detected.size(); ++k) {
      if (used[k]) continue;
      const std::int64_t overlap = std::min(truth[t].landing_ns, detected[k].landing_ns) -
                                   std::max(truth[t].takeoff_ns, detected[k].takeoff_ns);
      if (overlap > best) {
        best = overlap;
        m.detected = static_cast<long>(k);
      }
    }
    if (m.detected >= 0) used[static_cast<std::size_t>(m.detected)] = true;
    out.push_back(m);
  }
  return out;
}

namespace {

std::string num(double v, const char* format) {
  if (!std::isfinite(v)) return "-";
  char b[64];
  std::snprintf(b, sizeof b, format, v);
  return b;
}
/// "31.2±0.4" in cm.
std::string cm(double v, double sigma) {
  if (!std::isfinite(v)) return "-";
  return num(v * 100.0, "%.1f") + (std::isfinite(sigma) ? "±" + num(sigma * 100.0, "%.1f") : "");
}

/// The values the error summary compares: name, unit factor, member.
struct Compared {
  const char* name;
  const char* unit;
  double scale;
  double rec::JumpRow::*value;
};
const Compared kCompared[] = {
    {"flight", "ms", 1e3, &rec::JumpRow::flight_time_s},
    {"h_flight", "cm", 1e2, &rec::JumpRow::height_flight_m},
    {"h_velocity", "cm", 1e2, &rec::JumpRow::height_velocity_m},
    {"apex", "cm", 1e2, &rec::JumpRow::apex_rise_m},
    {"v_takeoff", "m/s", 1.0, &rec::JumpRow::takeoff_velocity_mps},
    {"depth", "cm", 1e2, &rec::JumpRow::countermovement_depth_m},
    {"contact", "ms", 1e3, &rec::JumpRow::contact_time_s},
};

struct ErrorStats {
  std::size_t n = 0;
  double mean = 0.0, rms = 0.0, max_abs = 0.0;
};

ErrorStats error_stats(const Compared& c, const std::vector<rec::JumpRow>& jumps,
                       const std::vector<rec::JumpRow>& truth,
                       const std::vector<JumpMatch>& matches) {
  ErrorStats s;
  double sum = 0.0, sum2 = 0.0;
  for (const JumpMatch& m : matches) {
    if (m.detected < 0) continue;
    const double e =
        (jumps[static_cast<std::size_t>(m.detected)].*c.value - truth[m.truth].*c.value) * c.scale;
    if (!std::isfinite(e)) continue;
    ++s.n;
    sum += e;
    sum2 += e * e;
    s.max_abs = std::max(s.max_abs, std::abs(e));
  }
  if (s.n > 0) {
    s.mean = sum / static_cast<double>(s.n);
    s.rms = std::sqrt(sum2 / static_cast<double>(s.n));
  }
  return s;
}

std::string table_line(const rec::JumpRow& j, std::int64_t t0_ns, bool is_truth) {
  char b[400];
  const std::string peak = is_truth
                               ? "-"
                               : num(j.peak_landing_accel_mps2 / kStandardGravity_mps2, "%.1f") +
                                     (j.landing_saturated ? ">" : "");
  // the cm columns hold one '±' (2 bytes, 1 column)
  std::snprintf(b, sizeof b, "%-5s %8s %-9s %7s %12s %12s %12s %6s %7s %7s %8s %5s\n",
                is_truth ? "truth" : std::to_string(j.jump_id).c_str(),
                num(seconds(j.takeoff_ns, t0_ns), "%.3f").c_str(), j.kind.c_str(),
                num(j.flight_time_s * 1e3, "%.1f").c_str(),
                cm(j.height_flight_m, j.sigma_height_flight_m).c_str(),
                cm(j.height_velocity_m, j.sigma_height_velocity_m).c_str(),
                cm(j.apex_rise_m, j.sigma_apex_rise_m).c_str(),
                num(j.takeoff_velocity_mps, "%.2f").c_str(),
                num(j.countermovement_depth_m * 100.0, "%.1f").c_str(), peak.c_str(),
                num(j.contact_time_s * 1e3, "%.0f").c_str(), num(j.rsi, "%.2f").c_str());
  return b;
}

}  // namespace

HeightAgreement height_agreement(const rec::JumpRow& j) {
  HeightAgreement a;
  if (!std::isfinite(j.height_flight_m) || !std::isfinite(j.height_velocity_m)) return a;
  a.difference_m = j.height_flight_m - j.height_velocity_m;
  auto var = [](double sigma) { return std::isfinite(sigma) ? sigma * sigma : 0.0; };
  const double sigma = std::sqrt(var(j.sigma_height_flight_m) + var(j.sigma_height_velocity_m));
  a.sigmas = sigma > 0.0 ? std::abs(a.difference_m) / sigma : 0.0;
  a.agree = std::abs(a.difference_m) <= std::max(kHeightsAgree_m, 3.0 * sigma);
  return a;
}

std::string jumps_to_table(const std::vector<rec::JumpRow>& jumps,
                           const std::vector<rec::JumpRow>& truth, std::int64_t t0_ns,
                           const JumpTableContext& context) {
  const double sample_rate_hz = context.sample_rate_hz;
  std::string out;
  char b[400];
  std::snprintf(b, sizeof b, "%-5s %8s %-9s %7s %11s %11s %11s %6s %7s %7s %8s %5s\n", "jump",
                "time_s", "kind", "flight", "h_flight", "h_velocity", "apex", "v_to", "depth",
                "landing", "contact", "RSI");
  out += b;
  std::snprintf(b, sizeof b, "%-5s %8s %-9s %7s %13s %13s %13s %6s %7s %7s %8s %5s\n", "", "", "",
                "ms", "cm ±1σ", "cm ±1σ", "cm ±1σ", "m/s", "cm", "g", "ms", "");
  out += b;
  const std::vector<JumpMatch> matches = match_jumps(jumps, truth);
  std::vector<long> truth_of(jumps.size(), -1);
  for (const JumpMatch& m : matches)
    if (m.detected >= 0)
      truth_of[static_cast<std::size_t>(m.detected)] = static_cast<long>(m.truth);
  for (std::size_t k = 0; k < jumps.size(); ++k) {
    out += table_line(jumps[k], t0_ns, false);
    if (truth_of[k] >= 0)
      out += table_line(truth[static_cast<std::size_t>(truth_of[k])], t0_ns, true);
  }
  bool any_saturated = false;
  for (const auto& j : jumps) any_saturated = any_saturated || j.landing_saturated;
  if (any_saturated) out += "landing g with '>': the accelerometer clipped, a lower bound\n";
  for (const auto& j : jumps) {
    const HeightAgreement a = height_agreement(j);
    if (a.agree) continue;
    std::snprintf(b, sizeof b,
                  "jump %lld: h_flight and h_velocity disagree by %.1f cm (%.1f σ): the "
                  "landing posture differed from the take-off's, or the sensor moved against the "
                  "body (docs/jumps.md#which-height-to-trust)\n",
                  static_cast<long long>(j.jump_id), a.difference_m * 100.0, a.sigmas);
    out += b;
  }
  if (!jumps.empty() && sample_rate_hz > 0.0 && sample_rate_hz < kLegPushAliasedBelow_hz) {
    std::snprintf(b, sizeof b,
                  "sampled at %.0f Hz: from a shank or a foot, h_velocity and the apex can be "
                  "several cm off (the 40 ms push onto the toes falls between samples; "
                  "docs/jumps.md#what-100-hz-samples-of-a-leg-push-hold); from the trunk they "
                  "hold, and h_flight holds at every mount\n",
                  sample_rate_hz);
    out += b;
  }
  std::size_t smoothed = 0;
  for (const auto& j : jumps) smoothed += j.smoothed ? 1 : 0;
  if (smoothed > 0 && context.sigmas_filtered)
    out +=
        "σ of the smoothed jumps: the filter's (smoother.covariance = \"filtered\"), upper "
        "bounds of the smoothed σ\n";
  std::snprintf(b, sizeof b, "%zu jumps (%zu from the smoothed estimate, %zu filtered)\n",
                jumps.size(), smoothed, jumps.size() - smoothed);
  out += b;
  if (truth.empty()) return out;
  std::size_t missed = 0;
  for (const JumpMatch& m : matches) missed += m.detected < 0 ? 1 : 0;
  const std::size_t matched = truth.size() - missed;
  std::snprintf(b, sizeof b,
                "truth: %zu jumps, %zu matched, %zu missed, %zu detected without truth\n",
                truth.size(), matched, missed, jumps.size() - matched);
  out += b;
  out += "errors (detected - truth):";
  for (const Compared& c : kCompared) {
    const ErrorStats s = error_stats(c, jumps, truth, matches);
    if (s.n == 0) continue;
    std::snprintf(b, sizeof b, "  %s mean %+.2f RMS %.2f max %.2f %s;", c.name, s.mean, s.rms,
                  s.max_abs, c.unit);
    out += b;
  }
  out += "\n";
  return out;
}

namespace {
void jump_members(json::Writer& w, const rec::JumpRow& j, std::int64_t t0_ns) {
  w.member("jump_id", static_cast<long long>(j.jump_id)).member("kind", j.kind);
  w.member("takeoff_s", seconds(j.takeoff_ns, t0_ns))
      .member("landing_s", seconds(j.landing_ns, t0_ns))
      .member("start_s", seconds(j.start_ns, t0_ns))
      .member("lowest_s", seconds(j.lowest_ns, t0_ns))
      .member("end_s", seconds(j.end_ns, t0_ns));
  for (const rec::JumpMetric& m : rec::jump_metrics()) {
    w.member(m.column, j.*m.value);
    w.member(std::string("sigma_") + m.column, j.*m.sigma);
  }
  w.member("landing_saturated", j.landing_saturated).member("smoothed", j.smoothed);
}
}  // namespace

std::string jumps_to_json(const std::vector<rec::JumpRow>& jumps,
                          const std::vector<rec::JumpRow>& truth, std::int64_t t0_ns) {
  json::Writer w;
  const std::vector<JumpMatch> matches = match_jumps(jumps, truth);
  w.begin_object().key("jumps").begin_array();
  for (std::size_t k = 0; k < jumps.size(); ++k) {
    w.begin_object();
    jump_members(w, jumps[k], t0_ns);
    w.member("heights_agree", height_agreement(jumps[k]).agree);
    for (const JumpMatch& m : matches)
      if (m.detected == static_cast<long>(k))
        w.member("truth_index", static_cast<long long>(m.truth));
    w.end_object();
  }
  w.end_array();
  if (!truth.empty()) {
    w.key("truth").begin_array();
    for (const auto& j : truth) {
      w.begin_object();
      jump_members(w, j, t0_ns);
      w.end_object();
    }
    w.end_array();
    w.key("errors").begin_object();
    for (const Compared& c : kCompared) {
      const ErrorStats s = error_stats(c, jumps, truth, matches);
      if (s.n == 0) continue;
      w.key(c.name).begin_object();
      w.member("unit", c.unit).member("n", static_cast<long long>(s.n));
      w.member("mean", s.mean).member("rms", s.rms).member("max_abs", s.max_abs);
      w.end_object();
    }
    w.end_object();
  }
  w.end_object();
  return w.str();
}

std::string jumps_to_csv(const std::vector<rec::JumpRow>& jumps,
                         const std::vector<rec::JumpRow>& truth, std::int64_t t0_ns) {
  const std::vector<JumpMatch> matches = match_jumps(jumps, truth);
  std::string out = "jump_id,kind,takeoff_s,landing_s,start_s,lowest_s,end_s";
  for (const rec::JumpMetric& m : rec::jump_metrics())
    out += std::string(",") + m.column + ",sigma_" + m.column;
  out += ",landing_saturated,smoothed,heights_agree";
  if (!truth.empty()) {
    out += ",truth_kind,truth_takeoff_s";
    for (const rec::JumpMetric& m : rec::jump_metrics()) out += std::string(",truth_") + m.column;
  }
  out += "\n";
  auto value = [](double v) { return std::isfinite(v) ? json::number(v) : std::string(); };
  for (std::size_t k = 0; k < jumps.size(); ++k) {
    const rec::JumpRow& j = jumps[k];
    out += std::to_string(j.jump_id) + "," + j.kind + "," + value(seconds(j.takeoff_ns, t0_ns)) +
           "," + value(seconds(j.landing_ns, t0_ns)) + "," + value(seconds(j.start_ns, t0_ns)) +
           "," + value(seconds(j.lowest_ns, t0_ns)) + "," + value(seconds(j.end_ns, t0_ns));
    for (const rec::JumpMetric& m : rec::jump_metrics())
      out += "," + value(j.*m.value) + "," + value(j.*m.sigma);
    out += std::string(",") + (j.landing_saturated ? "1" : "0") + "," + (j.smoothed ? "1" : "0") +
           "," + (height_agreement(j).agree ? "1" : "0");
    if (!truth.empty()) {
      const rec::JumpRow* t = nullptr;
      for (const JumpMatch& m : matches)
        if (m.detected == static_cast<long>(k)) t = &truth[m.truth];
      out += "," + (t ? t->kind : std::string()) + "," +
             (t ? value(seconds(t->takeoff_ns, t0_ns)) : std::string());
      for (const rec::JumpMetric& m : rec::jump_metrics())
        out += "," + (t ? value(t->*m.value) : std::string());
    }
    out += "\n";
  }
  return out;
}

}  // namespace jt::app
