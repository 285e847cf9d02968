// Fuzz target of the recording reader (jt::rec::RecordingReader): the input is a (mutated)
// SQLite file, opened and read through the reader's whole API as the commands read it: meta,
// imu, truth, estimates, smoothed, segments, events, the streaming variants and the counts.
#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz_support.hpp"
#include "jumptrack/recording/reader.hpp"
#include "jumptrack/recording/schema.hpp"

namespace {

// Each read either succeeds or says why; a table read completely has count_rows() rows.
template <class R>
void read_all(const jt::rec::RecordingReader& r, jt::rec::Table t, const R& rows) {
  if (!rows.ok()) {
    jt::fuzz::require(!rows.message().empty(), "a failed read says why");
    return;
  }
  const auto n = r.count_rows(t);
  if (n.ok())
    jt::fuzz::require(n.value() == static_cast<std::int64_t>(rows.value().size()),
                      "count_rows() matches the rows read", jt::rec::table_name(t));
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using jt::rec::Table;
  // A fresh name per input would leave -wal/-shm files behind; remove them instead.
  for (const char* side : {"recording.db-wal", "recording.db-shm", "recording.db-journal"})
    jt::fuzz::remove_scratch(side);
  const std::string path = jt::fuzz::write_scratch("recording.db", data, size);
  jt::rec::RecordingReader r;
  if (auto s = r.open(path); !s.ok()) {
    jt::fuzz::require(!s.message().empty() && !r.is_open(), "a refused file says why");
    return 0;
  }
  jt::fuzz::require(r.format_version() >= jt::rec::kOldestReadableFormatVersion &&
                        r.format_version() <= jt::rec::kFormatVersion,
                    "an open file has a supported format_version");
  (void)r.read_meta();
  (void)r.get_meta_double("nominal_rate_hz");
  (void)r.get_meta_int("sim_seed");
  (void)r.get_meta("source");
  (void)r.true_sensor_errors();
  (void)r.check_imu_not_empty();
  read_all(r, Table::kImu, r.read_imu());
  read_all(r, Table::kTruth, r.read_truth());
  read_all(r, Table::kEstimate, r.read_estimates());
  read_all(r, Table::kSmoothed, r.read_smoothed());
  read_all(r, Table::kSegment, r.read_segments());
  read_all(r, Table::kEvent, r.read_events());
  // The streaming variants, stopped early as `eval` and `export` may stop them.
  int seen = 0;
  (void)r.for_each_imu([&](const jt::ImuSample&) { return ++seen < 3; });
  (void)r.for_each_estimate([&](const jt::rec::EstimateRow&) { return ++seen < 6; });
  r.close();
  jt::fuzz::require(!r.is_open(), "close() closes");
  return 0;
}
