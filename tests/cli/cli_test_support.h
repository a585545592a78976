// Runs the built `nauplius` program and captures its exit status and output.
#pragma once

#include <string>

namespace nauplius::testing {

struct CommandResult {
  int status = -1;
  std::string out;
  std::string err;
};

// Runs `nauplius <arguments>` without a shell: the text is split into words as a shell would
// (quotes and backslashes), then passed as the argument vector. Optional `input` is fed on standard
// input.
CommandResult RunNauplius(const std::string& arguments, const std::string& input = "");

// A fresh path in the test's temporary directory.
std::string TempPath(const std::string& name);

// Writes `text` to `path`.
void WriteFile(const std::string& path, const std::string& text);

// Number of '\n'-terminated lines in `text` (a final unterminated line counts).
int LineCount(const std::string& text);

}  // namespace nauplius::testing
