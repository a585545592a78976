// The figures of an extremal and of a sweep as every front end draws them (docs/cli.md
// "Figures"): the command line's gnuplot scripts (cli/extremal_report.cc, cli/sweep_command.cc)
// and Python's nauplius.plot / plot_sweep are both built from these lists, so they show the
// same panels with the same titles, axis labels, curves, colours and overlays. Labels are
// UTF-8 (θ₁, φ): cairo and matplotlib both draw them.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "nauplius/shooting/continuation/continuation.h"

namespace nauplius::shooting {

// One curve of a panel: a column of the trajectory table (result_json.h: t, x, y, phi,
// theta1, theta2, px, ..., ptheta2, u1, u2) against the panel's x column.
struct FigureCurve {
  std::string column;
  std::string label;        // legend text
  std::string color;        // #rrggbb: gnuplot's `lc rgb` and matplotlib both read it
  bool right_axis = false;  // against the panel's second y axis (y2_label)
  bool dashed = false;
};

// Which boundary arcs a panel over-draws: those of either leg (the leg plane), or of one leg
// (its angle over time).
enum class FigureArcs { kNone, kEitherLeg, kLeg1, kLeg2 };
const char* FigureArcsName(FigureArcs arcs);  // "none", "either", "theta1", "theta2"

struct FigurePanel {
  std::string name;  // stable identifier: "path", "orientation", "legs", "theta1", ...
  std::string title, x_label, y_label;
  std::string y2_label;  // empty: no second y axis
  std::string x_column;  // "t" or a state column
  std::vector<FigureCurve> curves;
  bool equal_scales = false;       // one unit is as long on both axes
  bool start_end_markers = false;  // the first sample a circle, the last a square
  bool leg_box = false;            // the box (1.2) and the singular lines S1, S2 (4.4)
  std::vector<double> levels;      // horizontal lines: the box's faces for this leg angle
  FigureArcs boundary_arcs = FigureArcs::kNone;  // over-drawn in kBoundaryArcColor
  bool conjugate_times = false;                  // vertical lines at the conjugate times in (0, T]
};

// Styles shared by every panel. The boundary arcs are thick orange under the curve, so that
// they are told apart from the singular lines (S1 red dashed, S2 grey dotted) and the box
// (black).
inline constexpr const char* kBoxColor = "#000000";
inline constexpr const char* kS1Color = "#d62728";
inline constexpr const char* kS2Color = "#7f7f7f";
inline constexpr const char* kBoundaryArcColor = "#ff7f0e";
inline constexpr const char* kConjugateTimeColor = "#2ca02c";
inline constexpr double kBoundaryArcWidth = 5.0;  // line width, in both front ends' points
inline constexpr const char* kStartLabel = "start";
inline constexpr const char* kEndLabel = "end";
inline constexpr const char* kBoundaryArcLabel = "boundary arc";
inline constexpr const char* kConjugateTimeLabel = "conjugate time";
inline constexpr const char* kBoxLabel = "leg box";
inline constexpr const char* kS1Label = "S1: θ₂ − θ₁ = ±2 arctan 2";
inline constexpr const char* kS2Label = "S2: θ₂ = θ₁ (mod 2π)";

// The six panels of an extremal's figure, in reading order (two rows of three): the body
// path with start and end, φ(t), the leg plane with the box, S1/S2 and boundary arcs, θ₁(t),
// θ₂(t), the controls and costates.
const std::vector<FigurePanel>& ExtremalFigurePanels();

// The two panels of a sweep's figure: the energy against the swept value (folds and branch
// points marked), and the leg paths of up to kSweepLegPaths points, each labelled by its value
// (the panel's curves are empty: one curve per sample point).
const std::vector<FigurePanel>& SweepFigurePanels();
inline constexpr int kSweepLegPaths = 5;
// Their colours, in order (none red or orange, the singular lines' and boundary arcs').
inline constexpr const char* kSampleColors[kSweepLegPaths] = {"#1f77b4", "#2ca02c", "#9467bd",
                                                              "#8c564b", "#17becf"};
inline constexpr const char* kFoldLabel = "fold";                 // an open triangle
inline constexpr const char* kBranchPointLabel = "branch point";  // an open square

// The leg paths that panel shows: up to kSweepLegPaths points spread evenly along the followed
// branch (its first and last included), each path thinned to at most kSweepLegSamples samples
// of the verified trajectory. In the sweep's JSON as "sample_legs" (docs/json.md).
struct SampleLegPath {
  double value = 0.0, energy = 0.0;
  std::vector<double> theta1, theta2;
};
inline constexpr std::size_t kSweepLegSamples = 400;
std::vector<SampleLegPath> SweepSampleLegPaths(const ContinuationResult& result);

// Both lists as JSON ({"extremal": [panel...], "sweep": [...], "sweep_leg_paths", "style":
// {...}}) for the Python module.
nlohmann::json FigureSpecJson();

}  // namespace nauplius::shooting
