// The importers (jumptrack import): each format on a few real lines pasted from the shared
// files (units, axes, timestamps, truth fields, NaN), every bad-input error with its message,
// the atomic write, the csv round trip of our own export, and one test per shared dataset that
// reads the real files (skipped when the shared data are absent: tests/support/shared_data.hpp).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "jumptrack/recording/csv_export.hpp"
#include "jumptrack/datasets/import.hpp"
#include "jumptrack/recording/reader.hpp"
#include "jumptrack/recording/schema.hpp"
#include "jumptrack/core/constants.hpp"
#include "recording_test_support.hpp"
#include "shared_data.hpp"

// Last: CppUTest redefines new/malloc for leak detection.
#include <CppUTest/TestHarness.h>

using namespace jt::rec;

namespace {

void write_text(const std::string& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

std::string meta_of(const ImportData& d, const std::string& key) {
  for (const auto& kv : d.meta)
    if (kv.first == key) return kv.second;
  return "<missing>";
}

double norm3(const float v[3]) {
  return std::sqrt(static_cast<double>(v[0]) * v[0] + static_cast<double>(v[1]) * v[1] +
                   static_cast<double>(v[2]) * v[2]);
}

/// Parses and expects failure; returns the message.
std::string parse_error(ImportFormat f, const std::vector<std::string>& in,
                        const ImportOptions& o = {}) {
  auto r = parse_import(f, in, o);
  CHECK_FALSE_TEXT(r.ok(), "expected the import to fail");
  return r.message();
}

const char* const kPyshoeHeader =
    "t_s,acc_x_mps2,acc_y_mps2,acc_z_mps2,gyro_x_radps,gyro_y_radps,gyro_z_radps,vicon_x_m,vicon_y_"
    "m,vicon_z_m,"
    "zv_shoe_opt,zv_ared_opt,zv_amvd_opt,zv_mbgtd_opt,zv_vicon_opt\n";
// 2017-11-22-11-22-03.csv lines 2-3, and a line from 3.16 s where the labels disagree.
const char* const kPyshoeRows =
    "0.0051913,-2.78189194097,0.29965848948199997,-9.35264366497,0.00396896712482,0.0123349372298,"
    "-0.00847847294062,-0.027581451797599996,0.0634275512077,0.125979013024,1,1,1,1,1\n"
    "0.010160356,-2.8412451704299997,0.315209785689,-9.33981516306,0.00362065760419,-0."
    "00110919959843,"
    "0.00157288601622,-0.0276005388154,0.06342131728900001,0.126002191379,1,1,1,1,1\n"
    "3.16009423,-2.78233880796,0.157069726522,-9.44859936291,0.09773683547969998,-0.0788369774818,"
    "-0.0591747276485,-0.0281960668321,0.0640617447635,0.123970153421,0,0,1,0,1\n";

const char* const kXioHeader =
    "Time (s),Gyroscope X (deg/s),Gyroscope Y (deg/s),Gyroscope Z (deg/s),Accelerometer X "
    "(g),Accelerometer Y "
    "(g),Accelerometer Z (g)\n";
// short_walk.csv lines 2-5: line 4 repeats line 3 exactly (a dt = 0 quirk of the file).
const char* const kXioRows =
    "0,-0.1428319,-0.7708032,-0.2320606,-0.4937814,0.2420433,0.8312204\n"
    "0.007531643,0.04228127,-0.7108852,-0.1710764,-0.4918555,0.2376524,0.8331317\n"
    "0.007531643,0.04228127,-0.7108852,-0.1710764,-0.4918555,0.2376524,0.8331317\n"
    "0.010042191,0.1039857,-0.8307213,-0.2930447,-0.492319,0.2425327,0.8365696\n";

const char* const kBroadHeader =
    "t_s,gyr_x_radps,gyr_y_radps,gyr_z_radps,acc_x_mps2,acc_y_mps2,acc_z_mps2,movement,opt_qw,opt_"
    "qx,opt_qy,opt_qz,"
    "opt_px_m,opt_py_m,opt_pz_m\n";
// Trial 09, part 1 lines 2-3 (rest, no OMC orientation) and part 2 lines 2-3 (movement).
const char* const kBroadPart1 =
    "0,0.002131047016685077,0.003195697860401617,-0.0031956978604016175,0.04875828800383582,0."
    "05996021226543749,"
    "9.783553125378162,0,nan,nan,nan,nan,0.0946408264367325,-0.5621402904337444,1."
    "2236578674547118\n"
    "0.0035,0.003195697860401618,0.003195697860401617,-0.0053267448770866945,-0.014025711996164189,"
    "-0.03617778773456252,9.821812125378163,0,nan,nan,nan,nan,0.0946408264367325,-0."
    "5621402904337444,"
    "1.2236578674547118\n";
const char* const kBroadPart2 =
    "54.054,-0.2045368803704674,0.38457282870143855,-1.561725850672282,-0.7850917119961642,0."
    "8074822122654376,"
    "9.893425125378162,1,0.7968396401778082,-0.0011491081523990572,0.011795603057439425,0."
    "6040746072632643,"
    "-0.006090008881513814,-0.052222926309170595,1.5964564345477477\n"
    "54.0575,-0.14807547906845087,0.5145387714511963,-1.5947492254492668,-0.018930711996164126,"
    "0.4052722122654374,9.807097125378162,1,0.7985330192268076,-0.0020294371087523945,0."
    "012522557442165568,"
    "0.6018173179168648,-0.006303304528502054,-0.05206848101936909,1.5961258949726438\n";

const char* const kNcsuHeader =
    "timestamp_ns,t_s,acc_x_g,acc_y_g,acc_z_g,gyro_x_radps,gyro_y_radps,gyro_z_radps,dvel_x_g_s,"
    "dvel_y_g_s,"
    "dvel_z_g_s,dtheta_x_rad,dtheta_y_rad,dtheta_z_rad\n";
// xplus.csv lines 2-3: +x up.
const char* const kNcsuRows =
    "1730147660436724498,0,0.99283612,-0.03946202,0.03641900,0.00536354,0.03680181,-0.00029719,0."
    "00099273,"
    "-0.00003876,0.00003675,0.00000335,0.00003732,0.00000076\n"
    "1730147660437723648,0.00099915,0.99228966,-0.04044139,0.03629276,0.00287682,0.03564964,-0."
    "00393389,"
    "0.00099254,-0.00004142,0.00003598,0.00000385,0.00003617,-0.00000265\n";

const char* const kImutkHeader =
    "t_s,acc_x_counts,acc_y_counts,acc_z_counts,gyro_x_counts,gyro_y_counts,gyro_z_counts\n";
const char* const kImutkRows =
    "0.02984,33108,33329,36429,32786,32429,32499\n0.039857,33096,33336,36437,32797,32410,32531\n";

}  // namespace

TEST_GROUP(ImportFormats) { test::TempDir dir; };

TEST(ImportFormats, PyshoeUnitsTimestampsTruthAndLabels) {
  const std::string f = dir.file("2017-11-22-11-22-03.csv");
  write_text(f, std::string(kPyshoeHeader) + kPyshoeRows);
  auto r = parse_import(ImportFormat::kPyshoe, {f});
  CHECK_OK(r);
  const ImportData& d = r.value();
  LONGS_EQUAL(3, d.imu.size());
  LONGS_EQUAL(3, d.truth.size());
  CHECK(d.imu[0].time_ns == 5191300);
  CHECK(d.imu[1].time_ns == 10160356);
  CHECK(d.imu[2].time_ns == 3160094230);
  // Already SI and our sign: the sensor's z points roughly down, so acc_z reads about -g.
  DOUBLES_EQUAL(-9.35264366497, d.imu[0].accel_sensor_mps2[2], 1e-5);
  DOUBLES_EQUAL(-2.78189194097, d.imu[0].accel_sensor_mps2[0], 1e-5);
  DOUBLES_EQUAL(0.0123349372298, d.imu[0].rate_sensor_radps[1], 1e-8);
  DOUBLES_EQUAL(9.80, norm3(d.imu[0].accel_sensor_mps2), 0.05);
  // Truth: Vicon position unchanged (left-handed frame), the rest unknown.
  const jt::TruthSample& t = d.truth[0];
  CHECK(t.time_ns == d.imu[0].time_ns);
  DOUBLES_EQUAL(-0.027581451797599996, t.pos_global_m[0], 0.0);
  DOUBLES_EQUAL(0.0634275512077, t.pos_global_m[1], 0.0);
  DOUBLES_EQUAL(0.125979013024, t.pos_global_m[2], 0.0);
  for (double q : t.quat) CHECK(std::isnan(q));
  for (int i = 0; i < 3; ++i) {
    CHECK(std::isnan(t.vel_global_mps[i]));
    CHECK(std::isnan(t.accel_global_mps2[i]));
    CHECK(std::isnan(t.rate_sensor_radps[i]));
  }
  CHECK_TRUE(d.truth[0].at_rest);
  CHECK_FALSE(d.truth[2].at_rest);  // zv_shoe_opt = 0
  STRCMP_EQUAL("import", meta_of(d, meta_key::kSource).c_str());
  STRCMP_EQUAL("pyshoe_vicon_foot", meta_of(d, meta_key::kDataset).c_str());
  STRCMP_EQUAL("2017-11-22-11-22-03", meta_of(d, meta_key::kTrial).c_str());
  STRCMP_EQUAL("2017-11-22-11-22-03.csv", meta_of(d, meta_key::kImportFiles).c_str());
  STRCMP_EQUAL("9.8029", meta_of(d, meta_key::kGravity).c_str());
  STRCMP_CONTAINS("LEFT-HANDED", meta_of(d, meta_key::kTruthFrame).c_str());
  STRCMP_CONTAINS("zv_shoe_opt", meta_of(d, meta_key::kTruthAtRestSource).c_str());

  ImportOptions o;
  o.pyshoe_rest_label = "vicon";
  auto v = parse_import(ImportFormat::kPyshoe, {f}, o);
  CHECK_OK(v);
  CHECK_TRUE(v.value().truth[2].at_rest);  // zv_vicon_opt = 1
  STRCMP_CONTAINS("zv_vicon_opt", meta_of(v.value(), meta_key::kTruthAtRestSource).c_str());
  o.pyshoe_rest_label = "foot";
  STRCMP_CONTAINS("unknown PyShoe rest label 'foot'",
                  parse_error(ImportFormat::kPyshoe, {f}, o).c_str());
}

TEST(ImportFormats, XioConvertsDegAndGAndKeepsRepeatedTimestamps) {
  const std::string f = dir.file("short_walk.csv");
  write_text(f, std::string(kXioHeader) + kXioRows);
  auto r = parse_import(ImportFormat::kXio, {f});
  CHECK_OK(r);
  const ImportData& d = r.value();
  LONGS_EQUAL(4, d.imu.size());
  CHECK(d.truth.empty());  // no fake truth rows
  CHECK(d.imu[0].time_ns == 0);
  CHECK(d.imu[1].time_ns == 7531643);
  CHECK(d.imu[2].time_ns == 7531643);  // kept, not resampled
  CHECK(d.imu[3].time_ns == 10042191);
  DOUBLES_EQUAL(0.8312204 * 9.81, d.imu[0].accel_sensor_mps2[2], 1e-5);  // z mostly up: +g
  DOUBLES_EQUAL(-0.4937814 * 9.81, d.imu[0].accel_sensor_mps2[0], 1e-5);
  DOUBLES_EQUAL(-0.7708032 * jt::kPi / 180.0, d.imu[0].rate_sensor_radps[1], 1e-8);
  DOUBLES_EQUAL(9.80, norm3(d.imu[0].accel_sensor_mps2), 0.05);
  STRCMP_EQUAL("true", meta_of(d, meta_key::kTruthLoopClosure).c_str());
  STRCMP_CONTAINS("1 repeated timestamps (dt = 0), 1 of them exact copies",
                  meta_of(d, meta_key::kImportNotes).c_str());
  STRCMP_CONTAINS("9.81", meta_of(d, meta_key::kImportUnits).c_str());
  const ImportSummary s = summarize_import(d);
  LONGS_EQUAL(1, s.zero_dt);
  DOUBLES_EQUAL(0.010042191, s.duration_s, 1e-12);
}

TEST(ImportFormats, BroadConcatenatesPartsWithQuaternionPositionAndMovement) {
  const std::string p1 = dir.file("09_x_part1of2.csv"), p2 = dir.file("09_x_part2of2.csv");
  write_text(p1, std::string(kBroadHeader) + kBroadPart1);
  write_text(p2, std::string(kBroadHeader) + kBroadPart2);
  auto r = parse_import(ImportFormat::kBroad, {p1, p2});
  CHECK_OK(r);
  const ImportData& d = r.value();
  LONGS_EQUAL(4, d.imu.size());
  LONGS_EQUAL(4, d.truth.size());
  CHECK(d.imu[1].time_ns == 3500000);
  CHECK(d.imu[2].time_ns == 54054000000);
  DOUBLES_EQUAL(9.783553125378162, d.imu[0].accel_sensor_mps2[2], 1e-5);  // z up reads +g
  DOUBLES_EQUAL(-1.561725850672282, d.imu[2].rate_sensor_radps[2], 1e-6);
  // Rest, no OMC orientation: quaternion NaN, position present.
  CHECK_TRUE(d.truth[0].at_rest);
  for (double q : d.truth[0].quat) CHECK(std::isnan(q));
  DOUBLES_EQUAL(1.2236578674547118, d.truth[0].pos_global_m[2], 0.0);
  CHECK(std::isnan(d.truth[0].vel_global_mps[0]));
  // Movement with orientation.
  CHECK_FALSE(d.truth[2].at_rest);
  DOUBLES_EQUAL(0.7968396401778082, d.truth[2].quat[0], 0.0);
  DOUBLES_EQUAL(0.6040746072632643, d.truth[2].quat[3], 0.0);
  DOUBLES_EQUAL(-0.052222926309170595, d.truth[2].pos_global_m[1], 0.0);
  STRCMP_EQUAL("09_x", meta_of(d, meta_key::kTrial).c_str());
  STRCMP_EQUAL("09_x_part1of2.csv; 09_x_part2of2.csv", meta_of(d, meta_key::kImportFiles).c_str());

  // A directory is expanded to its parts, in part order.
  std::filesystem::create_directory(dir.file("trial"));
  write_text(dir.file("trial/T_part2of2.csv"), std::string(kBroadHeader) + kBroadPart2);
  write_text(dir.file("trial/T_part1of2.csv"), std::string(kBroadHeader) + kBroadPart1);
  auto fromdir = parse_import(ImportFormat::kBroad, {dir.file("trial")});
  CHECK_OK(fromdir);
  LONGS_EQUAL(4, fromdir.value().imu.size());
  STRCMP_EQUAL("T", meta_of(fromdir.value(), meta_key::kTrial).c_str());

  // Parts out of order, or missing, are refused.
  STRCMP_CONTAINS("part 2of2 (", parse_error(ImportFormat::kBroad, {p2, p1}).c_str());
  STRCMP_CONTAINS("give the parts in order", parse_error(ImportFormat::kBroad, {p2, p1}).c_str());
  STRCMP_CONTAINS("has 2 parts, got 1", parse_error(ImportFormat::kBroad, {p1}).c_str());
}

TEST(ImportFormats, CsvReadsUnitsFromTheHeaderAndIgnoresIncrements) {
  const std::string f = dir.file("xplus.csv");
  write_text(f, std::string(kNcsuHeader) + kNcsuRows);
  auto r = parse_import(ImportFormat::kCsv, {f});
  CHECK_OK(r);
  const ImportData& d = r.value();
  LONGS_EQUAL(2, d.imu.size());
  CHECK(d.imu[0].time_ns == 1730147660436724498LL);  // the integer ns column, exactly
  CHECK(d.imu[1].time_ns == 1730147660437723648LL);
  DOUBLES_EQUAL(0.99283612 * jt::kStandardGravity_mps2, d.imu[0].accel_sensor_mps2[0],
                1e-5);  // +x up reads +g
  DOUBLES_EQUAL(-0.00029719, d.imu[0].rate_sensor_radps[2], 1e-9);
  CHECK_FALSE(d.imu[0].has_temperature);
  const std::string notes = meta_of(d, meta_key::kImportNotes);
  STRCMP_CONTAINS("t_s ignored (redundant with timestamp_ns)", notes.c_str());
  STRCMP_CONTAINS("ignored columns (not used by the filter): dvel_x_g_s, dvel_y_g_s",
                  notes.c_str());
  STRCMP_CONTAINS("dtheta_z_rad", notes.c_str());
  STRCMP_CONTAINS("acc_x_g x 9.80665", meta_of(d, meta_key::kImportUnits).c_str());
  STRCMP_EQUAL("1000.9", meta_of(d, meta_key::kNominalRateHz).c_str());

  // Degrees per second and seconds.
  const std::string g = dir.file("dps.csv");
  write_text(g,
             "t_s,accel_x_mps2,accel_y_mps2,accel_z_mps2,gyro_x_dps,gyro_y_dps,gyro_z_dps\n"
             "0.5,0,0,9.81,180,0,-90\n0.51,0,0,9.81,0,0,0\n");
  auto dps = parse_import(ImportFormat::kCsv, {g});
  CHECK_OK(dps);
  CHECK(dps.value().imu[0].time_ns == 500000000);
  DOUBLES_EQUAL(jt::kPi, dps.value().imu[0].rate_sensor_radps[0], 1e-6);
  DOUBLES_EQUAL(-1.57079633, dps.value().imu[0].rate_sensor_radps[2], 1e-6);
}

TEST(ImportFormats, AcceptsAByteOrderMarkCrlfAndBlankLines) {
  const std::string f = dir.file("bom.csv");
  write_text(f, std::string("\xEF\xBB\xBF") + kImutkHeader +
                    "0.02984,33108,33329,36429,32786,32429,32499\r\n\r\n" +
                    "0.039857,33096,33336,36437,32797,32410,32531\r\n");
  auto r = parse_import(ImportFormat::kImutk, {f});
  CHECK_OK(r);
  LONGS_EQUAL(2, r.value().imu.size());
  CHECK(r.value().imu[1].time_ns == 39857000);
}

TEST(ImportFormats, CsvColumnMapAndScalesReadRawCounts) {
  // A logger's own names, no units, raw counts: map them and give the LSB sizes.
  const std::string f = dir.file("raw.csv");
  write_text(f, "time,ax,ay,az,gx,gy,gz\n0.0,0,0,2048,16,0,0\n0.01,1024,0,2048,0,0,-32\n");
  ImportOptions o;
  o.csv_column_map = {{"time", "t_s"},     {"ax", "accel_x_g"},  {"ay", "accel_y_g"},
                      {"az", "accel_z_g"}, {"gx", "gyro_x_dps"}, {"gy", "gyro_y_dps"},
                      {"gz", "gyro_z_dps"}};
  o.csv_accel_scale = 1.0 / 2048.0;  // counts per g of a +-16 g range
  o.csv_rate_scale = 1.0 / 16.0;     // counts per deg/s
  auto r = parse_import(ImportFormat::kCsv, {f}, o);
  CHECK_OK(r);
  const ImportData& d = r.value();
  LONGS_EQUAL(2, d.imu.size());
  CHECK(d.imu[1].time_ns == 10000000);
  DOUBLES_EQUAL(jt::kStandardGravity_mps2, d.imu[0].accel_sensor_mps2[2],
                1e-5);  // 2048 counts = 1 g, z up
  DOUBLES_EQUAL(0.5 * jt::kStandardGravity_mps2, d.imu[1].accel_sensor_mps2[0], 1e-5);
  DOUBLES_EQUAL(jt::kDegToRad, d.imu[0].rate_sensor_radps[0], 1e-7);  // 16 counts = 1 deg/s
  DOUBLES_EQUAL(-2.0 * jt::kDegToRad, d.imu[1].rate_sensor_radps[2], 1e-7);
  const std::string units = meta_of(d, meta_key::kImportUnits);
  STRCMP_CONTAINS("--accel-scale", units.c_str());
  STRCMP_CONTAINS("ax as accel_x_g", units.c_str());

  // a source column the file does not have: named, with the columns it does have
  o.csv_column_map = {{"acc_x", "accel_x_g"}};
  auto bad = parse_import(ImportFormat::kCsv, {f}, o);
  CHECK_FALSE(bad.ok());
  STRCMP_CONTAINS(
      "--column acc_x=accel_x_g: the file has no column 'acc_x' (its columns: time, ax, ay",
      bad.message().c_str());
}

TEST(ImportFormats, CsvRoundTripsOurOwnExport) {
  const std::string src = dir.file("src.csv");
  write_text(src, std::string(kPyshoeHeader) + kPyshoeRows);
  auto a = parse_import(ImportFormat::kPyshoe, {src});
  CHECK_OK(a);
  a.value().imu[1].has_temperature = true;  // exercise the optional columns too
  a.value().imu[1].temperature_c = 31.25f;
  a.value().imu[2].flags = jt::kFlagGapBefore;
  a.value().imu[2].rate_sensor_radps[1] = test::kNaNf;
  CHECK_OK(write_import(a.value(), dir.file("a.db"), false));
  auto csv = export_csv(dir.file("a.db"), dir.file("csv"));
  CHECK_OK(csv);
  auto b = parse_import(ImportFormat::kCsv, {dir.file("csv/imu.csv")});
  CHECK_OK(b);
  LONGS_EQUAL(a.value().imu.size(), b.value().imu.size());
  for (std::size_t i = 0; i < a.value().imu.size(); ++i) {
    const auto &x = a.value().imu[i], &y = b.value().imu[i];
    CHECK(x.time_ns == y.time_ns);
    for (int k = 0; k < 3; ++k) {
      CHECK(test::same(x.accel_sensor_mps2[k], y.accel_sensor_mps2[k]));  // bit for bit
      CHECK(test::same(x.rate_sensor_radps[k], y.rate_sensor_radps[k]));
    }
    CHECK(x.has_temperature == y.has_temperature);
    if (x.has_temperature) CHECK(x.temperature_c == y.temperature_c);
    CHECK(x.flags == y.flags);
  }
  STRCMP_CONTAINS("1 empty/nan IMU cells read as NaN",
                  meta_of(b.value(), meta_key::kImportNotes).c_str());
}

TEST(ImportFormats, ImutkAppliesTheNominalScaleAndOffsets) {
  const std::string f = dir.file("xsens_mti_multiposition_raw_counts.csv");
  write_text(f, std::string(kImutkHeader) + kImutkRows);
  auto r = parse_import(ImportFormat::kImutk, {f});
  CHECK_OK(r);
  const ImportData& d = r.value();
  LONGS_EQUAL(2, d.imu.size());
  CHECK(d.imu[0].time_ns == 29840000);
  CHECK(d.imu[1].time_ns == 39857000);
  DOUBLES_EQUAL((36429.0 - 32360.0) / 415.0, d.imu[0].accel_sensor_mps2[2],
                1e-5);  // +z up: about +9.8
  DOUBLES_EQUAL((33108.0 - 33123.0) / 415.0, d.imu[0].accel_sensor_mps2[0], 1e-6);
  DOUBLES_EQUAL((32429.0 - 32466.0) / 4758.0, d.imu[0].rate_sensor_radps[1], 1e-7);
  CHECK(d.truth.empty());
  STRCMP_EQUAL("nominal", meta_of(d, "import_scaling").c_str());
  STRCMP_EQUAL("9.81744", meta_of(d, meta_key::kGravity).c_str());
  STRCMP_CONTAINS("NOMINALLY SCALED", meta_of(d, meta_key::kImportUnits).c_str());
}

TEST_GROUP(ImportErrors) {
  test::TempDir dir;
  std::string file(const std::string& name, const std::string& text) {
    const std::string p = dir.file(name);
    write_text(p, text);
    return p;
  }
};

TEST(ImportErrors, UnknownAndMissingColumnsAndUnits) {
  std::string h(kPyshoeHeader);
  h.insert(h.size() - 1, ",heel_m");
  const std::string extra = file("extra.csv", h + "1,2,3,4,5,6,7,8,9,10,1,1,1,1,1,0\n");
  const std::string m = parse_error(ImportFormat::kPyshoe, {extra});
  STRCMP_CONTAINS(
      (extra + ":1: column 16 'heel_m': unknown column for a pyshoe file; expected only: t_s")
          .c_str(),
      m.c_str());

  const std::string missing =
      file("missing.csv", std::string(kXioHeader).substr(0, std::string(kXioHeader).rfind(',')) +
                              "\n0,1,2,3,4,5\n");
  STRCMP_CONTAINS((missing + ":1: missing column 'Accelerometer Z (g)' for a xio file").c_str(),
                  parse_error(ImportFormat::kXio, {missing}).c_str());

  const std::string unit =
      file("unit.csv",
           "t_s,acc_x_ms2,acc_y_g,acc_z_g,gyro_x_radps,gyro_y_radps,gyro_z_radps\n0,1,2,3,4,5,6\n");
  STRCMP_CONTAINS((unit + ":1: column 2 'acc_x_ms2': unknown unit 'ms2' for an accelerometer "
                          "column: expected mps2 or g")
                      .c_str(),
                  parse_error(ImportFormat::kCsv, {unit}).c_str());
  const std::string gunit =
      file("gunit.csv",
           "t_s,acc_x_g,acc_y_g,acc_z_g,gyro_x_rads,gyro_y_radps,gyro_z_radps\n0,1,2,3,4,5,6\n");
  STRCMP_CONTAINS("unknown unit 'rads' for a gyroscope column: expected radps or dps",
                  parse_error(ImportFormat::kCsv, {gunit}).c_str());
  const std::string unk = file("unk.csv",
                               "t_s,acc_x_g,acc_y_g,acc_z_g,gyro_x_radps,gyro_y_radps,gyro_z_radps,"
                               "baro_pa\n0,1,2,3,4,5,6,7\n");
  STRCMP_CONTAINS((unk + ":1: column 8 'baro_pa': unknown column; expected: time_ns").c_str(),
                  parse_error(ImportFormat::kCsv, {unk}).c_str());
  const std::string notime =
      file("notime.csv",
           "acc_x_g,acc_y_g,acc_z_g,gyro_x_radps,gyro_y_radps,gyro_z_radps\n1,2,3,4,5,6\n");
  STRCMP_CONTAINS("missing time column: expected time_ns, timestamp_ns or t_s",
                  parse_error(ImportFormat::kCsv, {notime}).c_str());
  const std::string noz =
      file("noz.csv", "t_s,acc_x_g,acc_y_g,gyro_x_radps,gyro_y_radps,gyro_z_radps\n1,2,3,4,5,6\n");
  STRCMP_CONTAINS("missing accelerometer column for axis z",
                  parse_error(ImportFormat::kCsv, {noz}).c_str());
  const std::string dup = file("dup.csv",
                               "t_s,acc_x_g,accel_x_mps2,acc_y_g,acc_z_g,gyro_x_radps,gyro_y_radps,"
                               "gyro_z_radps\n0,1,1,2,3,4,5,6\n");
  STRCMP_CONTAINS("column 3 'accel_x_mps2': duplicate column (also column 2)",
                  parse_error(ImportFormat::kCsv, {dup}).c_str());
}

TEST(ImportErrors, NonNumericFieldsNamesFileLineAndColumn) {
  const std::string f = file("bad.csv", std::string(kPyshoeHeader) + kPyshoeRows +
                                            "3.2,abc,0,9.8,0,0,0,0,0,0,1,1,1,1,1\n");
  STRCMP_CONTAINS((f + ":5: column 2 'acc_x_mps2': expected a number, found 'abc'").c_str(),
                  parse_error(ImportFormat::kPyshoe, {f}).c_str());
  const std::string n =
      file("nan.csv", std::string(kPyshoeHeader) + "3.2,nan,0,9.8,0,0,0,0,0,0,1,1,1,1,1\n");
  STRCMP_CONTAINS((n + ":2: column 2 'acc_x_mps2': expected a finite number, found 'nan'").c_str(),
                  parse_error(ImportFormat::kPyshoe, {n}).c_str());
  const std::string e = file("empty_field.csv", std::string(kImutkHeader) + "0.1,1,2,,4,5,6\n");
  STRCMP_CONTAINS(
      (e + ":2: column 4 'acc_z_counts': expected an integer, found an empty field").c_str(),
      parse_error(ImportFormat::kImutk, {e}).c_str());
  const std::string l =
      file("label.csv", std::string(kPyshoeHeader) + "3.2,0,0,9.8,0,0,0,0,0,0,2,1,1,1,1\n");
  STRCMP_CONTAINS((l + ":2: column 11 'zv_shoe_opt': expected 0 or 1, found '2'").c_str(),
                  parse_error(ImportFormat::kPyshoe, {l}).c_str());
  const std::string c = file("count.csv", std::string(kXioHeader) + "0,1,2,3,4,5\n");
  STRCMP_CONTAINS((c + ":2: expected 7 comma-separated fields (as in the header), found 6").c_str(),
                  parse_error(ImportFormat::kXio, {c}).c_str());
}

TEST(ImportErrors, TimestampsMustNotDecrease) {
  const std::string back =
      file("back.csv", std::string(kXioHeader) + kXioRows + "0.009,0,0,0,0,0,1\n");
  STRCMP_CONTAINS((back + ":6: column 1 'Time (s)': time goes backwards: 0.009 (9000000 ns) after "
                          "10042191 ns at line 5")
                      .c_str(),
                  parse_error(ImportFormat::kXio, {back}).c_str());
  // Equal timestamps: a known x-io quirk (accepted above); in PyShoe they mean a broken file.
  const std::string eq = file("eq.csv", std::string(kPyshoeHeader) +
                                            "0.1,0,0,9.8,0,0,0,0,0,0,1,1,1,1,1\n"
                                            "0.1,0,0,9.8,0,0,0,0,0,0,1,1,1,1,1\n");
  STRCMP_CONTAINS((eq + ":3: column 1 't_s': repeated timestamp").c_str(),
                  parse_error(ImportFormat::kPyshoe, {eq}).c_str());
  // Across BROAD parts too.
  const std::string p1 = file("B_part1of2.csv", std::string(kBroadHeader) + kBroadPart2);
  const std::string p2 = file("B_part2of2.csv", std::string(kBroadHeader) + kBroadPart1);
  STRCMP_CONTAINS(
      (p2 + ":2: column 1 't_s': time goes backwards: 0 (0 ns) after 54057500000 ns at " + p1 +
       ":3")
          .c_str(),
      parse_error(ImportFormat::kBroad, {p1, p2}).c_str());
}

TEST(ImportErrors, EmptyFilesAndInputCounts) {
  const std::string empty = file("empty.csv", "");
  STRCMP_CONTAINS((empty + " is empty: expected a header line").c_str(),
                  parse_error(ImportFormat::kXio, {empty}).c_str());
  const std::string header = file("header.csv", kImutkHeader);
  STRCMP_CONTAINS((header + ":1: header only, no data rows").c_str(),
                  parse_error(ImportFormat::kImutk, {header}).c_str());
  STRCMP_CONTAINS("no such file: ",
                  parse_error(ImportFormat::kCsv, {dir.file("none.csv")}).c_str());
  STRCMP_CONTAINS("pyshoe takes exactly one input file (one trial = one recording), got 2",
                  parse_error(ImportFormat::kPyshoe, {header, header}).c_str());
  STRCMP_CONTAINS("unknown import format 'vicon': expected pyshoe, xio, broad, csv or imutk",
                  parse_import_format("vicon").message().c_str());
}

TEST(ImportErrors, ValuesOutsideTheirBoundsAndTimeRange) {
  const std::string h =
      "t_s,accel_x_mps2,accel_y_mps2,accel_z_mps2,rate_x_radps,rate_y_radps,"
      "rate_z_radps\n";
  const std::string ok = "0,0.1,0.2,9.8,0.01,0.02,0.03\n";
  const std::string a = file("a.csv", h + ok + "0.001,1e39,0.2,9.8,0.01,0.02,0.03\n");
  auto ra = parse_import(ImportFormat::kCsv, {a}, {});
  CHECK(ra.code == jt::ErrorCode::kBadInput);
  STRCMP_CONTAINS((a + ":3: column 2 'accel_x_mps2': '1e39' is 1e+39 m/s² as acceleration, "
                       "outside -2000 .. 2000 m/s²")
                      .c_str(),
                  ra.message().c_str());
  // just inside the bound is kept as written
  const std::string edge = file("edge.csv", h + "0,2000,-2000,9.8,200,-200,0\n");
  auto re = parse_import(ImportFormat::kCsv, {edge}, {});
  CHECK_TEXT(re.ok(), re.message().c_str());
  DOUBLES_EQUAL(2000.0, re.value().imu[0].accel_sensor_mps2[0], 0.0);
  DOUBLES_EQUAL(-200.0, re.value().imu[0].rate_sensor_radps[1], 0.0);
  const std::string i = file("i.csv", h + ok + "0.001,0.1,-inf,9.8,0.01,0.02,0.03\n");
  STRCMP_CONTAINS((i + ":3: column 3 'accel_y_mps2': expected a finite number (or nan for missing "
                       "data), found '-inf'")
                      .c_str(),
                  parse_error(ImportFormat::kCsv, {i}).c_str());
  const std::string t = file("t.csv", h + ok + "1e10,0.1,0.2,9.8,0.01,0.02,0.03\n");
  STRCMP_CONTAINS((t + ":3: column 1 't_s': time '1e10' s is outside ±4e+09 s").c_str(),
                  parse_error(ImportFormat::kCsv, {t}).c_str());
  // a scale that pushes a valid cell past the bound; a scale outside its own range
  ImportOptions big;
  big.csv_accel_scale = 1e3;
  STRCMP_CONTAINS("'2000' is 2e+06 m/s² as acceleration",
                  parse_error(ImportFormat::kCsv, {edge}, big).c_str());
  big.csv_accel_scale = 1e300;
  auto rs = parse_import(ImportFormat::kCsv, {edge}, big);
  CHECK(rs.code == jt::ErrorCode::kUsage);
  STRCMP_CONTAINS("--accel-scale 1e+300: expects a factor in 1e-06 .. 1e+06", rs.message().c_str());
  // raw counts (imutk): (counts - offset) / scale checked in SI
  const std::string c = file(
      "c.csv", std::string(kImutkHeader) + "0.1,1,2,3,4,5,6\n" + "0.2,1,2,3,99999999999,5,6\n");
  STRCMP_CONTAINS((c + ":3: column 5 'gyro_x_counts': '99999999999' is").c_str(),
                  parse_error(ImportFormat::kImutk, {c}).c_str());
}

TEST(ImportErrors, LineEndingsAndLineLimits) {
  const std::string lf = std::string(kXioHeader) + kXioRows;
  std::string cr = lf, crlf;
  std::replace(cr.begin(), cr.end(), '\n', '\r');
  for (char ch : lf) crlf += ch == '\n' ? std::string("\r\n") : std::string(1, ch);
  auto a = parse_import(ImportFormat::kXio, {file("lf.csv", lf)}, {});
  auto b = parse_import(ImportFormat::kXio, {file("cr.csv", cr)}, {});
  auto d = parse_import(ImportFormat::kXio, {file("crlf.csv", crlf)}, {});
  CHECK_TEXT(a.ok(), a.message().c_str());
  CHECK_TEXT(b.ok(), b.message().c_str());
  CHECK_TEXT(d.ok(), d.message().c_str());
  CHECK(a.value().imu.size() >= 2);
  LONGS_EQUAL(a.value().imu.size(), b.value().imu.size());
  LONGS_EQUAL(a.value().imu.size(), d.value().imu.size());
  for (std::size_t k = 0; k < a.value().imu.size(); ++k) {
    CHECK(a.value().imu[k].time_ns == b.value().imu[k].time_ns);
    CHECK(a.value().imu[k].time_ns == d.value().imu[k].time_ns);
    DOUBLES_EQUAL(a.value().imu[k].accel_sensor_mps2[2], b.value().imu[k].accel_sensor_mps2[2], 0);
  }
  const std::string longline =
      file("long.csv", std::string(kXioHeader) + std::string(70000, '1') + "\n");
  STRCMP_CONTAINS((longline + ":2: line longer than 65536 bytes").c_str(),
                  parse_error(ImportFormat::kXio, {longline}).c_str());
  const std::string commas = file("commas.csv", std::string(300, ',') + "\n1\n");
  STRCMP_CONTAINS((commas + ":1: more than 256 comma-separated fields").c_str(),
                  parse_error(ImportFormat::kCsv, {commas}).c_str());
}

TEST(ImportErrors, WriteIsAtomicAndNeverOverwritesByAccident) {
  const std::string f = file("w.csv", std::string(kPyshoeHeader) + kPyshoeRows);
  auto d = parse_import(ImportFormat::kPyshoe, {f});
  CHECK_OK(d);
  const std::string out = dir.file("out.db");
  CHECK_OK(write_import(d.value(), out, false));
  RecordingReader r;
  CHECK_OK(r.open(out));
  CHECK(r.count_rows(Table::kImu).value() == 3);
  CHECK(r.count_rows(Table::kTruth).value() == 3);
  auto truth = r.read_truth();
  CHECK_OK(truth);
  CHECK(std::isnan(truth.value()[0].quat[0]));  // NaN survives as NULL
  CHECK(std::isnan(truth.value()[0].vel_global_mps[2]));
  DOUBLES_EQUAL(0.125979013024, truth.value()[0].pos_global_m[2], 0.0);
  CHECK_TRUE(truth.value()[0].at_rest);
  CHECK(r.get_meta(meta_key::kSource).value() == "import");
  r.close();

  auto again = write_import(d.value(), out, false);
  CHECK_FALSE(again.ok());
  STRCMP_CONTAINS((out + " already exists: refusing to overwrite it (pass --overwrite").c_str(),
                  again.message().c_str());
  d.value().imu.pop_back();
  CHECK_OK(write_import(d.value(), out, true));
  CHECK_OK(r.open(out));
  CHECK(r.count_rows(Table::kImu).value() == 2);
  r.close();

  // A failed write leaves nothing behind: neither the output nor the temporary file.
  auto bad = write_import(d.value(), dir.file("no_such_dir/out.db"), false);
  CHECK_FALSE(bad.ok());
  int files = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir.path())) {
    const std::string n = e.path().filename().string();
    CHECK_TEXT(n.find(".tmp-") == std::string::npos, n.c_str());
    ++files;
  }
  // w.csv and out.db: a closed recording is one file, and reading it above made no -wal / -shm
  LONGS_EQUAL(2, files);
}

// ---- the shared datasets, whole files ----------------------------------------------------

namespace {

const std::string kShared = jt::test::shared_data_dir();

// Skipped (ctest "Skipped") when absent, a failure with JT_REQUIRE_SHARED_DATA=1.
bool have_shared(const std::string& sub) { return jt::test::need_shared_data(kShared + "/" + sub); }

/// Mean specific-force vector over samples [0, n).
void mean_accel(const ImportData& d, std::size_t n, double out[3]) {
  out[0] = out[1] = out[2] = 0.0;
  n = std::min(n, d.imu.size());
  for (std::size_t i = 0; i < n; ++i)
    for (int k = 0; k < 3; ++k) out[k] += d.imu[i].accel_sensor_mps2[k];
  for (int k = 0; k < 3; ++k) out[k] /= static_cast<double>(n);
}

double mean_norm(const ImportData& d, std::size_t n) {
  double s = 0.0;
  n = std::min(n, d.imu.size());
  for (std::size_t i = 0; i < n; ++i) s += norm3(d.imu[i].accel_sensor_mps2);
  return s / static_cast<double>(n);
}

std::vector<std::string> split_line(const std::string& line) {
  std::vector<std::string> f;
  std::stringstream ss(line);
  std::string x;
  while (std::getline(ss, x, ',')) f.push_back(x);
  return f;
}

}  // namespace

TEST_GROUP(ImportSharedData){};

TEST(ImportSharedData, PyshoeTrials) {
  if (!have_shared("pyshoe_vicon_foot")) return;
  std::ifstream summary(kShared + "/pyshoe_vicon_foot/trials_summary.csv");
  std::string line;
  std::getline(summary, line);  // trial,samples,duration_s,vicon_end_minus_start_m,...
  // The trials are the summary's rows (21 since issue 13's data note, 7 before): each one has
  // its CSV file, and every CSV file here is one of them.
  std::set<std::string> listed, files;
  for (const auto& e : std::filesystem::directory_iterator(kShared + "/pyshoe_vicon_foot"))
    if (e.path().extension() == ".csv" && e.path().filename() != "trials_summary.csv")
      files.insert(e.path().stem().string());
  while (std::getline(summary, line)) {
    const auto f = split_line(line);
    CHECK_TEXT(listed.insert(f[0]).second, ("listed twice: " + f[0]).c_str());
    const std::string path = kShared + "/pyshoe_vicon_foot/" + f[0] + ".csv";
    auto r = parse_import(ImportFormat::kPyshoe, {path});
    CHECK_OK(r);
    const ImportData& d = r.value();
    const ImportSummary s = summarize_import(d);
    CHECK_TEXT(s.samples == std::stoll(f[1]), f[0].c_str());
    CHECK(s.truth_rows == s.samples);
    DOUBLES_EQUAL(std::stod(f[2]), s.duration_s, 2e-9);
    DOUBLES_EQUAL(200.0, s.mean_rate_hz, 0.1);
    CHECK(s.dt_max_s < 0.010);  // "occasional gaps up to about 9 ms"
    // Truth unchanged: its end-start distance is the summary's.
    const auto &p0 = d.truth.front().pos_global_m, &p1 = d.truth.back().pos_global_m;
    DOUBLES_EQUAL(std::stod(f[3]),
                  std::sqrt((p1[0] - p0[0]) * (p1[0] - p0[0]) + (p1[1] - p0[1]) * (p1[1] - p0[1]) +
                            (p1[2] - p0[2]) * (p1[2] - p0[2])),
                  1e-9);
    // Initial rest by the dataset's labels: |acc| = 9.803 (PyShoe's g 9.8029).
    // The labelled initial rest is >= 85 samples in every trial, but at the optimised threshold
    // it may include the start of the motion: use its first 0.3 s.
    std::size_t rest = 0;
    while (rest < d.truth.size() && d.truth[rest].at_rest) ++rest;
    CHECK_TEXT(rest >= 60, f[0].c_str());
    DOUBLES_EQUAL(9.803, mean_norm(d, 60), 0.015);
  }
  // The README's "21 of the 56 upstream trials are here" (7 before issue 16's data note).
  LONGS_EQUAL(21, static_cast<long>(listed.size()));
  CHECK_TEXT(listed == files, "trials_summary.csv and the trial CSV files differ");
}

TEST(ImportSharedData, XioShortWalk) {
  if (!have_shared("xio_gait_tracking_ngimu")) return;
  auto r = parse_import(ImportFormat::kXio, {kShared + "/xio_gait_tracking_ngimu/short_walk.csv"});
  CHECK_OK(r);
  const ImportSummary s = summarize_import(r.value());
  LONGS_EQUAL(16539, s.samples);
  LONGS_EQUAL(0, s.truth_rows);
  DOUBLES_EQUAL(41.6, s.duration_s, 0.05);
  DOUBLES_EQUAL(397.0, s.mean_rate_hz, 1.0);
  DOUBLES_EQUAL(0.00251, s.dt_median_s, 0.00002);
  LONGS_EQUAL(205, s.zero_dt);  // kept
  CHECK(s.dt_max_s > 0.012 && s.dt_max_s < 0.013);
  DOUBLES_EQUAL(9.81, mean_norm(r.value(), 400), 0.1);  // first second at rest, x-io's 9.81 per g
}

TEST(ImportSharedData, BroadTrials) {
  if (!have_shared("broad_omc")) return;
  struct Trial {
    const char* name;
    long samples;
    double duration_s, quat_nan_percent;
  };
  // The README's table of the trials here (samples, duration, opt_quat NaN %).
  const Trial kReadme[] = {{"02_undisturbed_slow_rotation_B", 53240, 186.3, 3.2},
                           {"09_undisturbed_fast_rotation_with_breaks_B", 53711, 188.0, 1.3},
                           {"14_undisturbed_slow_translation_with_breaks_B", 55402, 193.9, 7.0},
                           {"24_disturbed_tapping_A", 57746, 202.1, 8.4},
                           {"27_disturbed_phone_vibration_B", 54952, 192.3, 5.8},
                           {"30_disturbed_stationary_magnet_C", 50059, 175.2, 2.7}};
  // The trials are the folders here (6 since issue 13's data note, 2 before); each one is a
  // trial of trials.json and a row of published_6d.csv.
  auto read_all = [](const std::string& path) {
    std::ifstream in(path);
    return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  };
  const std::string json = read_all(kShared + "/broad_omc/trials.json");
  const std::string published = read_all(kShared + "/broad_omc/published_6d.csv");
  std::set<std::string> trials;
  for (const auto& e : std::filesystem::directory_iterator(kShared + "/broad_omc"))
    if (e.is_directory()) trials.insert(e.path().filename().string());
  CHECK(!trials.empty());
  for (const std::string& name : trials) {
    CHECK_TEXT(json.find("\"" + name + "\": {") != std::string::npos,
               ("not in trials.json: " + name).c_str());
    CHECK_TEXT(published.find("\n" + name + ",") != std::string::npos,
               ("not in published_6d.csv: " + name).c_str());
    const Trial* tr = nullptr;
    for (const Trial& t : kReadme)
      if (name == t.name) tr = &t;
    CHECK_TEXT(tr != nullptr, ("not in the README's table: " + name).c_str());
    auto r = parse_import(ImportFormat::kBroad, {kShared + "/broad_omc/" + name});
    CHECK_OK(r);
    const ImportData& d = r.value();
    const ImportSummary s = summarize_import(d);
    LONGS_EQUAL(tr->samples, s.samples);
    LONGS_EQUAL(tr->samples, s.truth_rows);
    DOUBLES_EQUAL(tr->duration_s, s.duration_s, 0.05);
    DOUBLES_EQUAL(1.0 / 0.0035, s.mean_rate_hz, 1e-6);
    DOUBLES_EQUAL(0.0035, s.dt_max_s, 1e-9);  // the parts join without a gap
    long nan_q = 0;
    for (const auto& t : d.truth) nan_q += std::isnan(t.quat[0]) ? 1 : 0;
    DOUBLES_EQUAL(tr->quat_nan_percent,
                  100.0 * static_cast<double>(nan_q) / static_cast<double>(s.samples), 0.1);
    // Rest for the first 30 s, movement at 50 s (every trial here: README's rest phases).
    CHECK_TRUE(d.truth[static_cast<std::size_t>(10.0 / 0.0035)].at_rest);
    CHECK_FALSE(d.truth[static_cast<std::size_t>(50.0 / 0.0035)].at_rest);
    // The quaternion maps sensor to ENU: at rest R(q)·acc = (0.02, -0.03, 9.82) in 09 and 14,
    // (-0.01…0.03, -0.04…-0.01, 9.82…9.85) in every trial here (README).
    double sum[3] = {0, 0, 0};
    long n = 0;
    for (std::size_t i = 0; i < d.truth.size() && d.truth[i].time_ns < 30000000000LL; ++i) {
      const auto& q = d.truth[i].quat;
      if (std::isnan(q[0])) continue;
      const double w = q[0], x = q[1], y = q[2], z = q[3];
      const float* a = d.imu[i].accel_sensor_mps2;
      sum[0] += (1 - 2 * (y * y + z * z)) * a[0] + 2 * (x * y - w * z) * a[1] +
                2 * (x * z + w * y) * a[2];
      sum[1] += 2 * (x * y + w * z) * a[0] + (1 - 2 * (x * x + z * z)) * a[1] +
                2 * (y * z - w * x) * a[2];
      sum[2] += 2 * (x * z - w * y) * a[0] + 2 * (y * z + w * x) * a[1] +
                (1 - 2 * (x * x + y * y)) * a[2];
      ++n;
    }
    CHECK(n > 1000);
    DOUBLES_EQUAL(0.0, sum[0] / static_cast<double>(n), 0.1);
    DOUBLES_EQUAL(0.0, sum[1] / static_cast<double>(n), 0.1);
    DOUBLES_EQUAL(9.835, sum[2] / static_cast<double>(n), 0.02);
  }
}

TEST(ImportSharedData, ImutkNominalScaleGivesTheStatedGravity) {
  if (!have_shared("imu_tk_xsens_multiposition")) return;
  auto r = parse_import(
      ImportFormat::kImutk,
      {kShared + "/imu_tk_xsens_multiposition/xsens_mti_multiposition_raw_counts.csv"});
  CHECK_OK(r);
  const ImportSummary s = summarize_import(r.value());
  LONGS_EQUAL(51175, s.samples);
  DOUBLES_EQUAL(511.718 - 0.02984, s.duration_s,
                1e-9);  // the file ends at 511.718 (README: 511.71816)
  DOUBLES_EQUAL(100.0, s.mean_rate_hz, 0.05);
  DOUBLES_EQUAL(0.009, s.dt_min_s, 1e-9);
  DOUBLES_EQUAL(0.0104, s.dt_max_s, 1e-9);
  // README: with these offsets and scales the initial static block has |mean| = 9.8174, +z up.
  double m[3];
  mean_accel(r.value(), 4500, m);  // the first 45 s of the ~51 s rest
  DOUBLES_EQUAL(9.8174, std::sqrt(m[0] * m[0] + m[1] * m[1] + m[2] * m[2]), 0.01);
  CHECK(m[2] > 9.7);
}

TEST(ImportSharedData, NcsuSixFacesEachNamedAxisReadsPlusG) {
  if (!have_shared("ncsu_airbrakes_six_face")) return;
  struct Face {
    const char* name;
    int axis;
    double sign;
    std::size_t rest_samples;  // the README's initial rest at ~1 kHz
  };
  for (const Face& fc :
       {Face{"xplus", 0, 1.0, 100}, Face{"xminus", 0, -1.0, 1200}, Face{"yplus", 1, 1.0, 10},
        Face{"yminus", 1, -1.0, 370}, Face{"zplus", 2, 1.0, 1300}, Face{"zminus", 2, -1.0, 2400}}) {
    auto r = parse_import(ImportFormat::kCsv,
                          {kShared + "/ncsu_airbrakes_six_face/" + fc.name + ".csv"});
    CHECK_OK(r);
    const ImportSummary s = summarize_import(r.value());
    CHECK_TEXT(s.duration_s > 1.3 && s.duration_s < 4.3, fc.name);  // 1.4-4.2 s clips
    DOUBLES_EQUAL(1000.0, 1.0 / s.dt_median_s, 10.0);
    double m[3];
    mean_accel(r.value(), fc.rest_samples, m);
    DOUBLES_EQUAL(jt::kStandardGravity_mps2, fc.sign * m[fc.axis], 0.25);  // 0.980-1.000 g at rest
    const double norm = std::sqrt(m[0] * m[0] + m[1] * m[1] + m[2] * m[2]);
    CHECK_TEXT(norm > 0.975 * jt::kStandardGravity_mps2 && norm < 1.005 * jt::kStandardGravity_mps2,
               fc.name);
    STRCMP_CONTAINS("dvel_x_g_s", meta_of(r.value(), meta_key::kImportNotes).c_str());
  }
}
