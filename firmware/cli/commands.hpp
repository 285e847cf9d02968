// The jumptrack subcommands. Each command file adds its CLI11 subcommand and returns the
// function that runs it; main() dispatches to the one that was parsed.
#pragma once

#include <CLI/CLI.hpp>

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "jumptrack/app/config.hpp"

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

// Shared helpers (common.cpp).
/// Prints "jumptrack: <message>" to stderr and returns 1 (the exit code).
int fail(const std::string& message);
/// Loads a --config file (the defaults when empty); reports errors with file and line.
/// The configuration file (defaults when path is empty) with the --set KEY=VALUE overrides;
/// on error prints it (file, line, key) and returns nothing.
std::optional<app::AppConfig> config_or_report(const std::string& path,
                                               const std::vector<std::string>& overrides = {});
/// Adds the repeatable --set KEY=VALUE option to a command.
void add_set_option(CLI::App* sub, std::vector<std::string>& overrides);

}  // namespace jt::cli
