#include "nauplius/cli/gnuplot.h"

#include <fcntl.h>
#include <fmt/format.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>

#include "nauplius/core/errors.h"
#include "nauplius/core/growth_vector.h"
#include "nauplius/shooting/io/files.h"

extern char** environ;

namespace nauplius::cli {

namespace {

struct ProgramResult {
  bool started = false;
  int status = -1;
  std::string output;  // standard output and error, at most kMaxOutput bytes
};

// argv[0] is looked up in PATH; nothing is interpreted by a shell.
ProgramResult RunProgram(const std::vector<std::string>& argv) {
  constexpr std::size_t kMaxOutput = 4096;
  ProgramResult result;
  int pipe_fds[2];
  if (::pipe2(pipe_fds, O_CLOEXEC) != 0) return result;
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, pipe_fds[1], STDOUT_FILENO);
  posix_spawn_file_actions_adddup2(&actions, pipe_fds[1], STDERR_FILENO);
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  pid_t pid = 0;
  const int spawned = posix_spawnp(&pid, args[0], &actions, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  ::close(pipe_fds[1]);
  if (spawned != 0) {
    ::close(pipe_fds[0]);
    return result;
  }
  result.started = true;
  char buffer[1024];
  for (;;) {
    const ssize_t n = ::read(pipe_fds[0], buffer, sizeof buffer);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    if (result.output.size() < kMaxOutput) result.output.append(buffer, std::size_t(n));
  }
  ::close(pipe_fds[0]);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  result.status = status;
  return result;
}

void ReplaceAll(std::string& text, const std::string& token, const std::string& value) {
  for (std::size_t at = text.find(token); at != std::string::npos;
       at = text.find(token, at + value.size())) {
    text.replace(at, token.size(), value);
  }
}

std::string FirstLine(std::string text) {
  for (char& c : text) {
    if (c == '\n' || c == '\r') c = ' ';
  }
  return text.substr(0, 200);
}

}  // namespace

std::string GnuplotQuoted(const std::string& text) {
  std::string quoted = "'";
  for (char c : text) {
    // A line break would end the script line; paths never contain one (files.h refuses them).
    if (static_cast<unsigned char>(c) < 0x20) c = ' ';
    quoted += c == '\'' ? std::string("''") : std::string(1, c);
  }
  return quoted + "'";
}

std::string GnuplotTerminal(const std::string& path, int width, int height) {
  const std::string extension = std::filesystem::path(path).extension().string();
  const std::string size = std::to_string(width) + "," + std::to_string(height);
  if (extension == ".png") return "pngcairo size " + size + " font ',10'";
  if (extension == ".svg") return "svg size " + size + " font ',10'";
  if (extension == ".pdf") {  // pdfcairo sizes are lengths: 100 pixels to the inch
    return fmt::format("pdfcairo size {:g}in,{:g}in font ',10'", width / 100.0, height / 100.0);
  }
  throw core::InputError("--plot FILE must end in .png, .svg or .pdf, got '" + path + "'");
}

namespace {

// gnuplot exits 0 when the disk fills mid-image: a PNG must end with its IEND chunk (the last
// 12 bytes: length 0, "IEND", CRC), an SVG with </svg>, a PDF with %%EOF. Checked before the
// rename.
bool ImageComplete(const std::string& path, const std::string& extension) {
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) return false;
  const std::streamoff size = in.tellg();
  if (size < 64) return false;
  const std::streamoff tail = std::min<std::streamoff>(size, 64);
  std::string end(static_cast<std::size_t>(tail), '\0');
  in.seekg(size - tail);
  in.read(end.data(), tail);
  if (extension == ".svg") return end.find("</svg>") != std::string::npos;
  if (extension == ".pdf") return end.find("%%EOF") != std::string::npos;
  return end.compare(end.size() - 8, 4, "IEND") == 0;
}

}  // namespace

void RenderGnuplot(const std::string& output_path, const std::string& script,
                   const std::vector<std::string>& data) {
  std::vector<std::unique_ptr<shooting::TemporaryOutput>> data_files;
  std::string text = script;
  // The temporary files' names are ours: a failure is reported by the user's path.
  auto write = [&](const std::string& path, const std::string& content) {
    try {
      shooting::WriteFileAtomically(path, content);
    } catch (const core::IoError& e) {
      const std::string why = e.what();
      const std::size_t colon = why.rfind(": ");
      throw core::IoError("--plot '" + output_path + "' could not be written" +
                          (colon == std::string::npos ? "" : why.substr(colon)));
    }
  };
  for (std::size_t i = 0; i < data.size(); ++i) {
    data_files.push_back(std::make_unique<shooting::TemporaryOutput>(output_path, ".data"));
    write(data_files.back()->path(), data[i]);
    ReplaceAll(text, "@DATA" + std::to_string(i) + "@", GnuplotQuoted(data_files.back()->path()));
  }
  shooting::TemporaryOutput image(output_path);
  ReplaceAll(text, "@OUTPUT@", GnuplotQuoted(image.path()));
  shooting::TemporaryOutput script_file(output_path, ".gp");
  write(script_file.path(), text);
  const ProgramResult run = RunProgram({"gnuplot", script_file.path()});
  if (!run.started) {
    throw core::IoError("cannot run gnuplot for --plot (is gnuplot-nox installed?)");
  }
  if (!WIFEXITED(run.status) || WEXITSTATUS(run.status) != 0) {
    throw core::IoError("gnuplot failed for --plot '" + output_path +
                        "': " + FirstLine(run.output));
  }
  if (!ImageComplete(image.path(), std::filesystem::path(output_path).extension().string())) {
    // Named by the user's path, never the internal temporary file.
    throw core::IoError("--plot '" + output_path + "' could not be written whole (disk full?)");
  }
  image.Commit();
}

void LegPaths::Add(const shooting::Extremal& extremal) {
  std::vector<double> theta1, theta2;
  for (const auto& z : extremal.verification.states) {
    theta1.push_back(z[3]);
    theta2.push_back(z[4]);
  }
  Add(theta1, theta2);
}

void LegPaths::Add(const std::vector<double>& theta1, const std::vector<double>& theta2) {
  for (std::size_t i = 0; i < std::min(theta1.size(), theta2.size()); ++i) {
    data_ += fmt::format("{:.10g} {:.10g}\n", theta1[i], theta2[i]);
    range_[0] = std::min(range_[0], theta1[i]), range_[1] = std::max(range_[1], theta1[i]);
    range_[2] = std::min(range_[2], theta2[i]), range_[3] = std::max(range_[3], theta2[i]);
  }
  if (theta1.empty() || theta2.empty()) data_ += "0 0\n";  // keeps the block indices
  data_ += "\n\n";
}

std::string LegPaths::PanelCommands(const std::string& title) const {
  shooting::FigurePanel panel = shooting::SweepFigurePanels().at(1);
  panel.title = title;
  return PanelSetup(panel) + fmt::format("set xrange [{}:{}]\nset yrange [{}:{}]\n",
                                         range_[0] - 0.3, range_[1] + 0.3, range_[2] - 0.3,
                                         range_[3] + 0.3);
}

std::string PanelSetup(const shooting::FigurePanel& panel, const std::string& x_label) {
  // Labels are literal text (noenhanced): '_' or '^' in a boundary condition stay as typed.
  std::string s = "set title " + GnuplotQuoted(panel.title) + " noenhanced\n";
  s += "set xlabel " + GnuplotQuoted(x_label.empty() ? panel.x_label : x_label) + " noenhanced\n";
  s += "set ylabel " + GnuplotQuoted(panel.y_label) + " noenhanced\n";
  s += panel.equal_scales ? "set size ratio -1\n" : "set size noratio\n";
  if (!panel.y2_label.empty()) {
    s += "set y2label " + GnuplotQuoted(panel.y2_label) +
         " noenhanced\nset y2tics\nset ytics nomirror\n";
  }
  // The key outside the data, never over a curve; above it, where no axis label is (below,
  // gnuplot puts it on the x label).
  s += "set key outside top center horizontal noenhanced\n";
  if (panel.leg_box) {
    s += fmt::format("set object 1 rect from 0,pi to pi,2*pi fs empty border lc rgb '{}' lw 2\n",
                     shooting::kBoxColor);
    s += fmt::format("s1 = {:.17g}\n", core::kS1Angle);
  }
  return s;
}

std::string PanelReset() {
  return "unset object 1\nunset arrow\nunset y2label\nunset y2tics\nset ytics mirror\n"
         "set xtics autofreq\nset ytics autofreq\nset autoscale\nset size noratio\n";
}

std::string LegBoxLines() {
  return fmt::format(
      "NaN with lines lc rgb '{4}' lw 2 title {5}, for [k=-3:3] x+s1+2*pi*k lc rgb '{0}' dt 2 "
      "title (k == -3 ? {2} : ''), "
      "for [k=-3:3] x-s1+2*pi*k lc rgb '{0}' dt 2 notitle, "
      "for [k=-3:3] x+2*pi*k lc rgb '{1}' dt 3 title (k == -3 ? {3} : '')",
      shooting::kS1Color, shooting::kS2Color, GnuplotQuoted(shooting::kS1Label),
      GnuplotQuoted(shooting::kS2Label), shooting::kBoxColor, GnuplotQuoted(shooting::kBoxLabel));
}

}  // namespace nauplius::cli
