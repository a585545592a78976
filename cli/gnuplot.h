// Figures through gnuplot without a shell (docs/guarantees.md, "No shell on user text"): the
// program runs by posix_spawn with an argument vector, every path inside the script is a
// gnuplot single-quoted string (a ' doubled), and the image is written to a temporary file
// in the target folder and renamed only when gnuplot succeeded.
#pragma once

#include <string>
#include <vector>

namespace nauplius::cli {

// `text` as a gnuplot single-quoted string literal.
std::string GnuplotQuoted(const std::string& text);

// The terminal line for FILE.png or FILE.svg of the given size; throws core::InputError for
// another extension.
std::string GnuplotTerminal(const std::string& path, int width, int height);

// Runs gnuplot on `script` (which must contain the token @OUTPUT@ where the output file name
// goes, already quoted) with data files written first: data[i] goes to a temporary file
// whose quoted name replaces @DATA<i>@ in the script. Throws core::IoError when gnuplot is
// missing or fails (with its first message), leaving no file behind.
void RenderGnuplot(const std::string& output_path, const std::string& script,
                   const std::vector<std::string>& data);

}  // namespace nauplius::cli
