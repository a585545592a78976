// Shared plumbing of the `nauplius` subcommands (CLI.md): the --json destination, exit
// statuses, and the registration signature every subcommand file implements.
#pragma once

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <string>

namespace nauplius::cli {

// Exit statuses of CLI.md.
inline constexpr int kExitSuccess = 0;
inline constexpr int kExitNotConverged = 1;  // ran, but did not meet its tolerances
inline constexpr int kExitBadInput = 2;

// Options every subcommand accepts.
struct OutputOptions {
  std::string json_path;  // empty: human-readable text on stdout; "-": JSON on stdout
  bool text() const { return json_path.empty(); }
};

// Adds --json FILE to `command`.
void AddOutputOptions(CLI::App& command, OutputOptions& options);

// Writes `document` (pretty-printed) to options.json_path. Throws std::invalid_argument when
// the file cannot be written.
void EmitJson(const OutputOptions& options, const nlohmann::json& document);

// Each subcommand file registers itself; `exit_status` receives the command's status.
void RegisterBracketsCommand(CLI::App& app, int& exit_status);

}  // namespace nauplius::cli
