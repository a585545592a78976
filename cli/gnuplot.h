// Figures through gnuplot without a shell (docs/guarantees.md, "No shell on user text"): the
// program runs by posix_spawn with an argument vector, every path inside the script is a
// gnuplot single-quoted string (a ' doubled), and the image is written to a temporary file
// in the target folder and renamed only when gnuplot succeeded.
#pragma once

#include <numbers>
#include <string>
#include <vector>

#include "nauplius/shooting/io/figure_spec.h"
#include "nauplius/shooting/solver/extremal.h"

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

// The commands that set up one panel of shooting/io/figure_spec.h before its `plot`: title,
// axis labels (`x_label` replaces the panel's when not empty), equal scales, the second y axis,
// the key below the panel, and — for a leg-box panel — the box frame. PanelReset() undoes
// what a panel set, so that the next one starts clean.
std::string PanelSetup(const shooting::FigurePanel& panel, const std::string& x_label = "");
std::string PanelReset();

// The plot elements of a leg-box panel: the box's key entry and the singular lines S1 (red
// dashed) and S2 (grey dotted), each named once in the key; `s1` is defined by PanelSetup.
std::string LegBoxLines();

// The θ-plane paths of several extremals for a figure's leg panel: one gnuplot data block
// (index) per extremal, and the axis commands of a panel that shows them with the leg box
// (its frame and range; the singular lines are the caller's plot, with s1 defined here).
class LegPaths {
 public:
  void Add(const shooting::Extremal& extremal);
  void Add(const std::vector<double>& theta1, const std::vector<double>& theta2);
  const std::string& data() const { return data_; }
  // The setup of figure_spec.h's sweep leg panel with `title`, ranged over the paths and
  // the box.
  std::string PanelCommands(const std::string& title) const;

 private:
  std::string data_;
  // xmin, xmax, ymin, ymax of the paths, starting from the box.
  double range_[4] = {0.0, std::numbers::pi, std::numbers::pi, 2 * std::numbers::pi};
};

}  // namespace nauplius::cli
