// The jumptrack subcommands. Each command file adds its CLI11 subcommand and returns the
// function that runs it; main() dispatches to the one that was parsed.
#pragma once

#include <CLI/CLI.hpp>

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "jumptrack/app/config.hpp"
#include "jumptrack/core/result.hpp"

#ifndef JT_SOFTWARE_VERSION
#define JT_SOFTWARE_VERSION "0.0.0"
#endif

namespace jt::cli {

struct Command {
  CLI::App* app = nullptr;
  std::function<int()> run;
};

Command add_sim(CLI::App& app);
Command add_filter(CLI::App& app);
Command add_eval(CLI::App& app);
Command add_export(CLI::App& app);
Command add_segments(CLI::App& app);
Command add_import(CLI::App& app);
Command add_calibrate(CLI::App& app);
Command add_allan(CLI::App& app);
Command add_run(CLI::App& app);
Command add_jumps(CLI::App& app);

/// The exit codes of every command (README.md#exit-codes). A signal that stops `run` cleanly
/// (SIGINT, SIGTERM, SIGHUP, a closed --stream) is not a failure: 0.
enum ExitCode : int {
  kExitOk = 0,
  kExitFailed = 1,         ///< the command could not do its work (the message says why)
  kExitUsage = 2,          ///< bad command line, configuration file or --set value
  kExitBadInput = 3,       ///< an input file that cannot be read or holds invalid values
  kExitOutputRefused = 4,  ///< output exists (no --overwrite), is an input, or is being written
  kExitWriteFailed = 5,    ///< writing an output failed (disk full, I/O error, permissions)
  kExitDevice = 6,  ///< the sensor, bus or data-ready line failed (`run`, `calibrate --live`)
};

/// The exit code of a failed Status (kExitOk for success).
int exit_code(const Status& status);

// Shared helpers (common.cpp).
/// Prints "jumptrack: <message>" to stderr and returns kExitFailed.
int fail(const std::string& message);
/// Prints "jumptrack: <message>" to stderr and returns its exit_code().
int fail(const Status& status);
/// Prints "jumptrack: <message>" to stderr and returns kExitUsage (a bad command line).
int fail_usage(const std::string& message);
/// Loads a --config file (the defaults when empty); reports errors with file and line.
/// The configuration file (defaults when path is empty) with the --set KEY=VALUE overrides;
/// on error prints it (file, line, key) and returns nothing.
std::optional<app::AppConfig> config_or_report(const std::string& path,
                                               const std::vector<std::string>& overrides = {});
/// Adds the repeatable --set KEY=VALUE option to a command.
void add_set_option(CLI::App* sub, std::vector<std::string>& overrides);

}  // namespace jt::cli
