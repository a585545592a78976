// The `nauplius` command-line program (docs/cli.md): one subcommand per capability, JSON for
// scripts, text for people, exit status 0 / 1 (tolerances not met, I/O failure) / 2 (bad
// input) / 130 (interrupted), one line per message on standard error.
#include <CLI/CLI.hpp>
#include <exception>
#include <iostream>
#include <new>
#include <stdexcept>
#include <string>
#include <vector>

#include "nauplius/cli/command_support.h"
#include "nauplius/core/errors.h"
#include "nauplius/core/heap_reuse.h"

namespace {

// Error messages stay on one line (scripts grep them) and never carry terminal control bytes
// from the input (ESC, BEL, binary garbage): those are written as \xNN. UTF-8 text (bytes
// ≥ 0x80) passes, so Greek letters in our own messages stay readable.
std::string OneLine(const std::string& text) {
  std::string out;
  for (const char c : text) {
    const unsigned char byte = static_cast<unsigned char>(c);
    if (c == '\n' || c == '\r' || c == '\t') {
      out += ' ';
    } else if (byte < 0x20 || byte == 0x7f) {
      static const char* kHex = "0123456789abcdef";
      out += "\\x";
      out += kHex[byte >> 4];
      out += kHex[byte & 15];
    } else {
      out += c;
    }
  }
  while (!out.empty() && out.back() == ' ') out.pop_back();
  return out;
}

// Standard output that could not be written (a full disk, a closed pipe) is a failed run.
int CheckedExit(int status) {
  std::cout.flush();
  if (std::cout.fail()) {
    std::cerr << "nauplius: failed: could not write to standard output\n";
    return status == nauplius::cli::kExitBadInput ? status : nauplius::cli::kExitNotConverged;
  }
  return status;
}

// CLI11 checks required options before it complains about unknown ones; a user who mistyped
// an option wants to hear about the typo first.
std::string ParseErrorMessage(const CLI::App& app, const CLI::ParseError& e) {
  std::vector<std::string> unknown = app.remaining();
  for (const CLI::App* command : app.get_subcommands()) {
    for (const std::string& extra : command->remaining()) unknown.push_back(extra);
    for (const CLI::App* nested : command->get_subcommands()) {
      for (const std::string& extra : nested->remaining()) unknown.push_back(extra);
    }
  }
  if (unknown.empty()) return OneLine(e.what());
  return (app.get_subcommands().empty() ? "unknown subcommand '" : "unknown argument '") +
         unknown.front() + "'";
}

}  // namespace

int main(int argc, char** argv) {
  using namespace nauplius::cli;
  InstallInterruptHandler();
  nauplius::core::KeepFreedMemoryForReuse();  // faster solves (core/heap_reuse.h)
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
  RegisterAnalyzeCommand(app, exit_status);
  RegisterAtlasCommand(app, exit_status);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "nauplius: error: " << ParseErrorMessage(app, e) << " (see nauplius --help)\n";
    return kExitBadInput;
  } catch (const std::invalid_argument& e) {  // core::InputError and the like
    std::cerr << "nauplius: error: " << OneLine(e.what()) << '\n';
    return kExitBadInput;
  } catch (const std::bad_alloc&) {
    std::cerr << "nauplius: failed: out of memory\n";
    return kExitNotConverged;
  } catch (const std::exception& e) {  // core::IoError, core::NumericalError
    if (Interrupted()) return kExitInterrupted;
    std::cerr << "nauplius: failed: " << OneLine(e.what()) << '\n';
    return kExitNotConverged;
  }
  if (Interrupted() && exit_status != kExitSuccess) return kExitInterrupted;
  return CheckedExit(exit_status);
}
