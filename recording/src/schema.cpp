#include "jumptrack/recording/schema.hpp"

#include <array>

#include "jumptrack/recording/rows.hpp"

namespace jt::rec {
namespace {

// Unit suffix of a state block's value and of its variance.
struct Units {
  jt::state::Block block;
  const char* value;
  const char* variance;
};

constexpr Units kStateUnits[] = {
    {jt::state::kQuat, "", ""},
    {jt::state::kAccel, "_mps2", "_m2ps4"},
    {jt::state::kVel, "_mps", "_m2ps2"},
    {jt::state::kPos, "_m", "_m2"},
    {jt::state::kRate, "_radps", "_rad2ps2"},
    {jt::state::kBiasAccel, "_mps2", "_m2ps4"},
    {jt::state::kBiasRate, "_radps", "_rad2ps2"},
    {jt::state::kScaleAccel, "", ""},
};

const Units& units_of(int i) {
  for (const Units& u : kStateUnits) {
    if (i >= u.block.offset && i < u.block.end()) return u;
  }
  return kStateUnits[0];  // unreachable: the blocks cover 0..kSize-1 (state.hpp asserts it)
}

using Names = std::array<std::string, jt::state::kSize>;

Names make_state_names() {
  Names n;
  for (int i = 0; i < jt::state::kSize; ++i) {
    n[static_cast<std::size_t>(i)] = std::string(jt::state::kNames[i]) + units_of(i).value;
  }
  return n;
}

Names make_variance_names() {
  Names n;
  for (int i = 0; i < jt::state::kSize; ++i) {
    n[static_cast<std::size_t>(i)] =
        std::string("var_") + jt::state::kNames[i] + units_of(i).variance;
  }
  return n;
}

Column integer(std::string name) { return Column{std::move(name), ColumnType::kInteger, true}; }
Column real(std::string name) { return Column{std::move(name), ColumnType::kReal, false}; }
Column text(std::string name) { return Column{std::move(name), ColumnType::kText, true}; }
Column blob(std::string name) { return Column{std::move(name), ColumnType::kBlob, true}; }

void add_xyz(std::vector<Column>& cols, const char* prefix, const char* unit) {
  for (const char* axis : {"x", "y", "z"}) {
    cols.push_back(real(std::string(prefix) + axis + unit));
  }
}

std::vector<Column> make_meta() { return {text("key"), text("value")}; }

std::vector<Column> make_imu() {
  std::vector<Column> c{integer("time_ns")};
  add_xyz(c, "accel_", "_mps2");
  add_xyz(c, "rate_", "_radps");
  c.push_back(real("temperature_c"));
  c.push_back(integer("flags"));
  return c;
}

std::vector<Column> make_truth() {
  std::vector<Column> c{integer("time_ns")};
  for (const char* q : {"q_w", "q_x", "q_y", "q_z"}) c.push_back(real(q));
  add_xyz(c, "pos_", "_m");
  add_xyz(c, "vel_", "_mps");
  add_xyz(c, "accel_", "_mps2");
  add_xyz(c, "rate_", "_radps");
  c.push_back(integer("at_rest"));
  return c;
}

std::vector<Column> make_estimate() {
  std::vector<Column> c{integer("time_ns")};
  for (int i = 0; i < jt::state::kSize; ++i) c.push_back(real(state_column(i)));
  for (int i = 0; i < jt::state::kSize; ++i) c.push_back(real(variance_column(i)));
  c.push_back(integer("zero_velocity"));
  c.push_back(integer("status"));
  return c;
}

std::vector<Column> make_smoothed() {
  std::vector<Column> c = make_estimate();
  c.push_back(integer("segment_id"));
  return c;
}

// One row per block of packed estimate / smoothed rows (packed.hpp); time_ns is its first sample.
std::vector<Column> make_packed() {
  return {integer("time_ns"),    integer("end_ns"), integer("samples"),
          integer("segment_id"), blob("keys"),      blob("offset_ns"),
          blob("flags"),         blob("fast"),      blob("slow")};
}

std::vector<Column> make_event() { return {integer("time_ns"), text("kind"), text("text")}; }

// One row per closed movement segment (SegmentRow in rows.hpp); time_ns is its first sample.
std::vector<Column> make_segment() {
  std::vector<Column> c{integer("time_ns"), integer("end_ns"),          integer("segment_id"),
                        integer("samples"), integer("moving_start_ns"), integer("moving_end_ns"),
                        real("duration_s"), real("moving_duration_s")};
  add_xyz(c, "displacement_", "_m");
  add_xyz(c, "sigma_displacement_", "_m");
  c.push_back(real("displacement_m"));
  c.push_back(real("sigma_displacement_m"));
  c.push_back(real("peak_height_m"));
  c.push_back(real("sigma_peak_height_m"));
  c.push_back(integer("peak_time_ns"));
  c.push_back(integer("smoothed"));
  c.push_back(integer("truncated"));
  return c;
}

// One row per jump (JumpRow in rows.hpp), detected (`jump`) or true (`truth_jump`, the
// simulator's; sigma columns NULL); time_ns is the take-off.
std::vector<Column> make_jump() {
  std::vector<Column> c{integer("time_ns"),   integer("landing_ns"), integer("start_ns"),
                        integer("lowest_ns"), integer("end_ns"),     integer("jump_id"),
                        text("kind")};
  for (const JumpMetric& m : jump_metrics()) {
    c.push_back(real(m.column));
    c.push_back(real(std::string("sigma_") + m.column));
  }
  c.push_back(integer("landing_saturated"));
  c.push_back(integer("smoothed"));
  return c;
}

std::vector<std::string> make_sensor_error_keys() {
  std::vector<std::string> k;
  for (const char* a : {"x", "y", "z"}) k.push_back(std::string("true_bias_accel_") + a + "_mps2");
  for (const char* a : {"x", "y", "z"}) k.push_back(std::string("true_scale_accel_") + a);
  for (const char* a : {"x", "y", "z"}) k.push_back(std::string("true_bias_rate_") + a + "_radps");
  for (const char* a : {"x", "y", "z"}) k.push_back(std::string("true_scale_rate_") + a);
  for (const char* a : {"yz", "zx", "xy"}) {
    k.push_back(std::string("true_misalignment_accel_") + a + "_rad");
  }
  return k;
}

struct StateNames {
  Names state = make_state_names();
  Names variance = make_variance_names();
};

const StateNames& names() {
  static const StateNames n;
  return n;
}

struct Schema {
  std::vector<Column> meta = make_meta();
  std::vector<Column> imu = make_imu();
  std::vector<Column> truth = make_truth();
  std::vector<Column> estimate = make_estimate();
  std::vector<Column> smoothed = make_smoothed();
  std::vector<Column> event = make_event();
  std::vector<Column> segment = make_segment();
  std::vector<Column> jump = make_jump();
  std::vector<Column> packed = make_packed();
  std::vector<std::string> sensor_error_keys = make_sensor_error_keys();
};

const Schema& schema() {
  static const Schema s;
  return s;
}

// Build the tables during static initialisation (before main), so that leak checkers in the
// tests (CppUTest) never see these one-time allocations inside a test; the function-local
// statics keep other translation units' static initialisers safe.
[[maybe_unused]] const Schema& kBuiltEarly = schema();

}  // namespace

const char* table_name(Table table) {
  switch (table) {
    case Table::kMeta:
      return "meta";
    case Table::kImu:
      return "imu";
    case Table::kTruth:
      return "truth";
    case Table::kEstimate:
      return "estimate";
    case Table::kSmoothed:
      return "smoothed";
    case Table::kEvent:
      return "event";
    case Table::kSegment:
      return "segment";
    case Table::kJump:
      return "jump";
    case Table::kTruthJump:
      return "truth_jump";
    case Table::kEstimatePacked:
      return "estimate_packed";
    case Table::kSmoothedPacked:
      return "smoothed_packed";
  }
  return "?";
}

const std::vector<Column>& columns(Table table) {
  switch (table) {
    case Table::kMeta:
      return schema().meta;
    case Table::kImu:
      return schema().imu;
    case Table::kTruth:
      return schema().truth;
    case Table::kEstimate:
      return schema().estimate;
    case Table::kSmoothed:
      return schema().smoothed;
    case Table::kEvent:
      return schema().event;
    case Table::kSegment:
      return schema().segment;
    case Table::kJump:
    case Table::kTruthJump:
      return schema().jump;
    case Table::kEstimatePacked:
    case Table::kSmoothedPacked:
      return schema().packed;
  }
  return schema().meta;
}

const std::vector<JumpMetric>& jump_metrics() {
  static const std::vector<JumpMetric> m = {
      {"flight_time_s", &JumpRow::flight_time_s, &JumpRow::sigma_flight_time_s},
      {"height_flight_m", &JumpRow::height_flight_m, &JumpRow::sigma_height_flight_m},
      {"height_velocity_m", &JumpRow::height_velocity_m, &JumpRow::sigma_height_velocity_m},
      {"apex_rise_m", &JumpRow::apex_rise_m, &JumpRow::sigma_apex_rise_m},
      {"takeoff_velocity_mps", &JumpRow::takeoff_velocity_mps,
       &JumpRow::sigma_takeoff_velocity_mps},
      {"countermovement_depth_m", &JumpRow::countermovement_depth_m,
       &JumpRow::sigma_countermovement_depth_m},
      {"peak_landing_accel_mps2", &JumpRow::peak_landing_accel_mps2,
       &JumpRow::sigma_peak_landing_accel_mps2},
      {"contact_time_s", &JumpRow::contact_time_s, &JumpRow::sigma_contact_time_s},
      {"rsi", &JumpRow::rsi, &JumpRow::sigma_rsi},
      {"horizontal_displacement_m", &JumpRow::horizontal_displacement_m,
       &JumpRow::sigma_horizontal_displacement_m},
  };
  return m;
}

const std::string& state_column(int i) { return names().state[static_cast<std::size_t>(i)]; }
const std::string& variance_column(int i) { return names().variance[static_cast<std::size_t>(i)]; }
const std::vector<std::string>& sensor_error_meta_keys() { return schema().sensor_error_keys; }

}  // namespace jt::rec
