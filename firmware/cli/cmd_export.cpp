#include <cstdio>
#include <memory>
#include <string>

#include "commands.hpp"
#include "jumptrack/app/use_cases.hpp"

namespace jt::cli {
namespace {

int run_export(const std::string& in, const std::string& dir, bool overwrite) {
  auto r = app::export_recording(in, dir, overwrite);
  if (!r.ok()) return fail(r);
  for (const auto& f : r.value()) std::printf("%s\n", f.c_str());
  return 0;
}

struct ExportArgs {
  std::string in, dir;
  bool overwrite = false;
};

}  // namespace

Command add_export(CLI::App& app) {
  auto a = std::make_shared<ExportArgs>();
  CLI::App* sub = app.add_subcommand("export", "Write each table of a recording as CSV");
  sub->add_option("input", a->in, "recording")->required();
  sub->add_option("--csv", a->dir, "output directory")->required();
  sub->add_flag("--overwrite", a->overwrite, "replace existing CSV files");
  return {sub, [a] { return run_export(a->in, a->dir, a->overwrite); }};
}

}  // namespace jt::cli
