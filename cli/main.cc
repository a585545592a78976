// The `nauplius` command-line program (CLI.md): one subcommand per capability, JSON for
// scripts, text for people, exit status 0 / 1 (tolerances not met) / 2 (bad input).
#include <CLI/CLI.hpp>
#include <exception>
#include <iostream>
#include <stdexcept>
#include <string>
#include <vector>

#include "nauplius/cli/command_support.h"

namespace {

// Error messages stay on one line: scripts grep them.
std::string OneLine(std::string text) {
  for (char& c : text) {
    if (c == '\n' || c == '\r') c = ' ';
  }
  while (!text.empty() && text.back() == ' ') text.pop_back();
  return text;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace nauplius::cli;
  CLI::App app{
      "nauplius: energy-optimal strokes of a two-legged copepod nauplius (Pontryagin maximum "
      "principle, indirect multiple shooting)",
      "nauplius"};
  app.set_version_flag("--version", std::string("nauplius ") + NAUPLIUS_VERSION);
  app.require_subcommand(1);
  int exit_status = kExitSuccess;
  RegisterBracketsCommand(app, exit_status);
  RegisterFlowCommand(app, exit_status);
  RegisterSimulateCommand(app, exit_status);
  RegisterShootCommand(app, exit_status);
  RegisterAbnormalCommand(app, exit_status);
  RegisterPaperCommand(app, exit_status);
  RegisterSweepCommand(app, exit_status);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    // CLI11 checks required options before it complains about unknown ones; a user who
    // mistyped an option wants to hear about the typo first.
    std::string message = OneLine(e.what());
    std::vector<std::string> unknown = app.remaining();
    for (const CLI::App* command : app.get_subcommands()) {
      for (const std::string& extra : command->remaining()) unknown.push_back(extra);
    }
    if (!unknown.empty()) {
      message = (app.get_subcommands().empty() ? "unknown subcommand '" : "unknown argument '") +
                unknown.front() + "'";
    }
    std::cerr << "nauplius: error: " << message << " (see nauplius --help)\n";
    return kExitBadInput;
  } catch (const std::invalid_argument& e) {
    std::cerr << "nauplius: error: " << OneLine(e.what()) << '\n';
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::cerr << "nauplius: failed: " << OneLine(e.what()) << '\n';
    return kExitNotConverged;
  }
  return exit_status;
}
