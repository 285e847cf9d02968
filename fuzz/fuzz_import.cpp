// Fuzz target of one importer (built once per format: JT_FUZZ_FORMAT, JT_FUZZ_FILE_NAME): the
// input is the file's bytes, parsed through jt::rec::parse_import() as `jumptrack import` does.
// On success the result keeps the importer's contract: samples in time order, a summary.
#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz_support.hpp"
#include "jumptrack/datasets/import.hpp"

#ifndef JT_FUZZ_FORMAT
#error "JT_FUZZ_FORMAT (an ImportFormat enumerator, e.g. kCsv) must be defined"
#endif
#ifndef JT_FUZZ_FILE_NAME
#error "JT_FUZZ_FILE_NAME (the scratch file's name, e.g. \"trial.csv\") must be defined"
#endif

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = jt::fuzz::write_scratch(JT_FUZZ_FILE_NAME, data, size);
  const auto parsed = jt::rec::parse_import(jt::rec::ImportFormat::JT_FUZZ_FORMAT, {path});
  if (parsed.ok()) {
    const auto& d = parsed.value();
    jt::fuzz::require(!d.imu.empty(), "a successful import has samples");
    for (std::size_t i = 1; i < d.imu.size(); ++i)
      jt::fuzz::require(d.imu[i].time_ns >= d.imu[i - 1].time_ns,
                        "imported samples are in time order", std::to_string(i));
    const auto summary = jt::rec::summarize_import(d);
    jt::fuzz::require(summary.samples == static_cast<std::int64_t>(d.imu.size()),
                      "summary counts every sample");
  } else {
    jt::fuzz::require(!parsed.message().empty(), "a failed import says why");
  }
  return 0;
}
