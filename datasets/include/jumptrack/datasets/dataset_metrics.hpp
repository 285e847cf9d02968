// The shared datasets' own error metrics, computed exactly as each dataset's README defines them
// (../shared/data/*/README.md), so that our numbers compare with the published ones.
// docs/eval.md describes every metric and JSON key.
#pragma once

#include <array>
#include <cstddef>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "jumptrack/core/result.hpp"
#include "jumptrack/core/truth.hpp"
#include "jumptrack/recording/rows.hpp"

namespace jt::app {

using P3 = std::array<double, 3>;
using Q4d = std::array<double, 4>;  ///< (w, x, y, z), sensor -> global

constexpr double kNaNd = std::numeric_limits<double>::quiet_NaN();

// ---- PyShoe (pyshoe_vicon_foot) -------------------------------------------------------------

struct PyshoeArmse {
  double armse_m = kNaNd;       ///< mean over samples of sqrt((ex^2 + ey^2) / 2)
  std::size_t align_index = 0;  ///< the sample whose horizontal vectors define the rotation
  double rotation_rad = kNaNd;  ///< applied to the (mirrored) estimate about z
  std::size_t samples = 0;
};

/// PyShoe's horizontal ARMSE (README "Published results" 1-3): subtract the first positions;
/// rotate the estimate about z by the signed angle from its horizontal vector to the truth's at
/// the first sample where the estimate is >= align_distance_m (horizontal) from its start
/// (fallback_index if never); mean over samples of the RMS over x and y. mirror_estimate_y:
/// the estimate is in a right-handed z-up frame, the Vicon frame left-handed: y -> -y first.
/// est_m and truth_m are paired sample by sample (equal length).
PyshoeArmse pyshoe_armse_2d(const std::vector<P3>& est_m, const std::vector<P3>& truth_m,
                            bool mirror_estimate_y = true, double align_distance_m = 0.8,
                            std::size_t fallback_index = 300);

// ---- x-io (xio_gait_tracking_ngimu) ---------------------------------------------------------

struct LoopClosure {
  double displacement_m = kNaNd;  ///< |p_end - p_start|
  double horizontal_m = kNaNd;    ///< its x-y part
  double vertical_m = kNaNd;      ///< its z part (signed: end above start > 0)
};

/// The walk ends where it started: any final displacement is error.
LoopClosure loop_closure(const std::vector<P3>& est_m);

// ---- BROAD (broad_omc) ----------------------------------------------------------------------

struct BroadSample {
  double time_s = 0;
  Q4d q_est{}, q_opt{};  ///< q_opt may be NaN (no OMC data)
  P3 p_est{}, p_opt{};   ///< p_opt may be NaN
  bool moving = false;   ///< BROAD's movement flag
};

struct BroadRest {
  double start_s = 0, end_s = 0;
  double position_error_m = kNaNd;  ///< mean |p_est_aligned - p_opt| over the phase
  std::size_t samples = 0;          ///< with a finite p_opt
};

struct BroadErrors {
  double inclination_rmse_deg = kNaNd;  ///< during movement; heading-independent
  double heading_rmse_deg = kNaNd;      ///< during movement, after the initial heading alignment
  double total_rmse_deg = kNaNd;        ///< during movement, after the initial heading alignment
  double heading_offset_deg = kNaNd;    ///< removed from the estimate (first rest phase)
  std::size_t movement_samples = 0;     ///< moving and with a finite q_opt
  std::vector<BroadRest> rests;         ///< every rest phase (moving == false), the first included
};

/// BROAD's error angles of q_err = q_est (x) q_opt^-1 (example_code/broad_utils.py).
double broad_total_rad(const Q4d& q_err);
double broad_heading_rad(const Q4d& q_err);      ///< 2 atan(|z / w|)
double broad_inclination_rad(const Q4d& q_err);  ///< 2 acos(sqrt(w^2 + z^2))
Q4d broad_error_quat(const Q4d& q_est, const Q4d& q_opt);

/// Inclination during movement as BROAD defines it; heading and total after aligning the
/// estimate's heading to the optical one (circular mean of the heading of q_err over the first
/// rest phase); position at each rest phase after aligning the first rest pose (that heading,
/// and the mean positions over the first rest phase).
BroadErrors broad_errors(const std::vector<BroadSample>& samples);

// ---- Published numbers ----------------------------------------------------------------------

struct Published {
  double value;
  std::string by;  ///< who, where
};

/// err_shoe_m of trials_summary.csv for the 7 shared trials.
std::optional<Published> published_pyshoe(const std::string& trial);
/// The x-io published final displacement error (short_walk only).
std::optional<Published> published_xio(const std::string& trial);
/// BROAD's best 9D filter run with one parameter setting for all trials (Mahony, TAGP):
/// inclination RMSE in degrees, trials 09 and 14.
std::optional<Published> published_broad_inclination(const std::string& trial);

// ---- The report `jumptrack eval` prints -----------------------------------------------------

struct DatasetMetric {
  std::string key;    ///< JSON key, with its unit
  std::string label;  ///< table text
  double filtered = kNaNd, smoothed = kNaNd, published = kNaNd;
  std::string published_by;
};

struct DatasetRestRow {
  double start_s, end_s, filtered_m, smoothed_m;
};

struct DatasetReport {
  std::string dataset, trial;
  std::vector<DatasetMetric> metrics;
  std::vector<DatasetRestRow> rests;  ///< BROAD only
  std::vector<std::string> notes;     ///< alignment details
  std::size_t segments = 0;           ///< smoother segments of the filtered recording
  std::size_t rejected_segments = 0;  ///< of which smoothing was rejected (smoother_rejected)
};

/// The metrics of meta `dataset` (pyshoe_vicon_foot, xio_gait_tracking_ngimu, broad_omc);
/// nullopt for other recordings (simulator, csv). smoothed: the merged trajectory, if any.
Result<std::optional<DatasetReport>> dataset_report(
    const std::map<std::string, std::string>& meta, const std::vector<TruthSample>& truth,
    const std::vector<rec::EstimateRow>& filtered,
    const std::optional<std::vector<rec::EstimateRow>>& smoothed);

/// `"dataset": {...}` (a JSON member, for eval_to_json's extra_json).
std::string dataset_report_json(const DatasetReport& r);
std::string dataset_report_table(const DatasetReport& r);

}  // namespace jt::app
