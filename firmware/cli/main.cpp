// jumptrack: one binary, CLI11 subcommands (each has --help). Each lives in cli/cmd_*.cpp.
#include <vector>

#include "commands.hpp"

int main(int argc, char** argv) {
  CLI::App app{"jumptrack: inertial motion tracking (25-state float EKF) for small Linux boards"};
  app.set_version_flag("--version", JT_SOFTWARE_VERSION);
  app.require_subcommand(1);

  const std::vector<jt::cli::Command> commands = {
      jt::cli::add_sim(app),       jt::cli::add_filter(app),   jt::cli::add_eval(app),
      jt::cli::add_export(app),    jt::cli::add_segments(app), jt::cli::add_import(app),
      jt::cli::add_calibrate(app), jt::cli::add_allan(app),    jt::cli::add_run(app),
      jt::cli::add_jumps(app),
  };

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help and --version exit 0; every command-line error is a usage error.
    return app.exit(e) == 0 ? jt::cli::kExitOk : jt::cli::kExitUsage;
  }
  for (const auto& c : commands)
    if (c.app->parsed()) return c.run();
  return jt::cli::kExitUsage;
}
