#include <cstdio>

#include "commands.hpp"

namespace jt::cli {

int fail(const std::string& message) {
  std::fprintf(stderr, "jumptrack: %s\n", message.c_str());
  return 1;
}

std::optional<app::AppConfig> config_or_report(const std::string& path) {
  if (path.empty()) return app::AppConfig{};
  auto c = app::load_config(path);
  if (!c.ok()) {
    fail(c.error());
    return std::nullopt;
  }
  return c.value();
}

rec::WriterOptions writer_options(bool overwrite) {
  rec::WriterOptions o;
  o.mode = overwrite ? rec::OpenMode::kOverwrite : rec::OpenMode::kCreateNew;
  // Outputs made from other files (sim, filter) can be made again: no sync per commit (a
  // quarter of filter's time), one at close (RecordingWriter::close). `run` keeps its own.
  o.synchronous = rec::Synchronous::kOff;
  return o;
}

}  // namespace jt::cli
