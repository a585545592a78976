#include "nauplius/shooting/io/figure_spec.h"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <numbers>

#include "nauplius/core/growth_vector.h"

namespace nauplius::shooting {

namespace {

constexpr double kPi = std::numbers::pi;

// The curve colours: matplotlib's first ten, so that a Python user's own additions match.
constexpr const char* kBlue = "#1f77b4";
constexpr const char* kPurple = "#9467bd";
constexpr const char* kBrown = "#8c564b";
constexpr const char* kPink = "#e377c2";
constexpr const char* kOlive = "#bcbd22";
constexpr const char* kCyan = "#17becf";
constexpr const char* kGrey = "#7f7f7f";

FigurePanel TimePanel(std::string name, std::string title, std::string y_label,
                      std::vector<FigureCurve> curves) {
  FigurePanel panel;
  panel.name = std::move(name);
  panel.title = std::move(title);
  panel.x_label = "t";
  panel.y_label = std::move(y_label);
  panel.x_column = "t";
  panel.curves = std::move(curves);
  panel.conjugate_times = true;
  return panel;
}

FigurePanel PathPanel() {
  FigurePanel panel;
  panel.name = "path";
  panel.title = "body path (x, y)";
  panel.x_label = "x";
  panel.y_label = "y";
  panel.x_column = "x";
  panel.curves = {{"y", "path", kBlue}};
  panel.equal_scales = true;
  panel.start_end_markers = true;
  return panel;
}

FigurePanel LegPlanePanel() {
  FigurePanel panel;
  panel.name = "legs";
  panel.title = "leg plane (θ₁, θ₂)";
  panel.x_label = "θ₁ (rad)";
  panel.y_label = "θ₂ (rad)";
  panel.x_column = "theta1";
  panel.curves = {{"theta2", "legs", kBlue}};
  panel.equal_scales = true;
  panel.start_end_markers = true;
  panel.leg_box = true;
  panel.boundary_arcs = FigureArcs::kEitherLeg;
  return panel;
}

FigurePanel ControlPanel() {
  FigurePanel panel = TimePanel("controls", "controls u and costates p", "u (rad per unit time)",
                                {{"u1", "u₁", kBlue},
                                 {"u2", "u₂", kPurple},
                                 {"px", "px", kBrown, true, true},
                                 {"py", "py", kPink, true, true},
                                 {"pphi", "pφ", kOlive, true, true},
                                 {"ptheta1", "pθ₁", kCyan, true, true},
                                 {"ptheta2", "pθ₂", kGrey, true, true}});
  panel.y2_label = "p";
  return panel;
}

nlohmann::json PanelJson(const FigurePanel& panel) {
  nlohmann::json curves = nlohmann::json::array();
  for (const FigureCurve& c : panel.curves) {
    curves.push_back({{"column", c.column},
                      {"label", c.label},
                      {"color", c.color},
                      {"right_axis", c.right_axis},
                      {"dashed", c.dashed}});
  }
  return {{"name", panel.name},
          {"title", panel.title},
          {"x_label", panel.x_label},
          {"y_label", panel.y_label},
          {"y2_label", panel.y2_label},
          {"x_column", panel.x_column},
          {"curves", curves},
          {"equal_scales", panel.equal_scales},
          {"start_end_markers", panel.start_end_markers},
          {"leg_box", panel.leg_box},
          {"levels", panel.levels},
          {"boundary_arcs", FigureArcsName(panel.boundary_arcs)},
          {"conjugate_times", panel.conjugate_times}};
}

nlohmann::json PanelsJson(const std::vector<FigurePanel>& panels) {
  nlohmann::json list = nlohmann::json::array();
  for (const FigurePanel& panel : panels) list.push_back(PanelJson(panel));
  return list;
}

}  // namespace

const char* FigureArcsName(FigureArcs arcs) {
  switch (arcs) {
    case FigureArcs::kNone:
      return "none";
    case FigureArcs::kEitherLeg:
      return "either";
    case FigureArcs::kLeg1:
      return "theta1";
    case FigureArcs::kLeg2:
      return "theta2";
  }
  return "none";
}

const std::vector<FigurePanel>& ExtremalFigurePanels() {
  static const std::vector<FigurePanel> panels = [] {
    FigurePanel theta1 =
        TimePanel("theta1", "leg angle θ₁(t)", "θ₁ (rad)", {{"theta1", "θ₁", kBlue}});
    theta1.levels = {0.0, kPi};
    theta1.boundary_arcs = FigureArcs::kLeg1;
    FigurePanel theta2 =
        TimePanel("theta2", "leg angle θ₂(t)", "θ₂ (rad)", {{"theta2", "θ₂", kBlue}});
    theta2.levels = {kPi, 2 * kPi};
    theta2.boundary_arcs = FigureArcs::kLeg2;
    return std::vector<FigurePanel>{
        PathPanel(),
        TimePanel("orientation", "orientation φ(t)", "φ (rad)", {{"phi", "φ", kBlue}}),
        LegPlanePanel(),
        theta1,
        theta2,
        ControlPanel()};
  }();
  return panels;
}

const std::vector<FigurePanel>& SweepFigurePanels() {
  static const std::vector<FigurePanel> panels = [] {
    FigurePanel energy;
    energy.name = "energy";
    energy.title = "energy along the branch";
    energy.x_label = "{vary}";  // the swept boundary value's name, filled in by the front end
    energy.y_label = "energy E";
    FigurePanel legs = LegPlanePanel();
    legs.title = "leg paths of sample points";
    legs.curves.clear();
    legs.start_end_markers = false;
    legs.boundary_arcs = FigureArcs::kNone;
    return std::vector<FigurePanel>{energy, legs};
  }();
  return panels;
}

std::vector<SampleLegPath> SweepSampleLegPaths(const ContinuationResult& result) {
  std::vector<SampleLegPath> paths;
  const std::size_t points = result.points.size();
  const std::size_t count = std::min<std::size_t>(kSweepLegPaths, points);
  for (std::size_t j = 0; j < count; ++j) {
    const ContinuationPoint& point = result.points[count > 1 ? j * (points - 1) / (count - 1) : 0];
    SampleLegPath path{point.value, point.extremal.energy(), {}, {}};
    const auto& states = point.extremal.verification.states;
    const std::size_t stride =
        std::max<std::size_t>(1, (states.size() + kSweepLegSamples - 1) / kSweepLegSamples);
    for (std::size_t i = 0; i < states.size(); i += stride) {
      path.theta1.push_back(states[i][3]);
      path.theta2.push_back(states[i][4]);
    }
    if (!states.empty() && (states.size() - 1) % stride != 0) {  // the end is always shown
      path.theta1.push_back(states.back()[3]);
      path.theta2.push_back(states.back()[4]);
    }
    paths.push_back(std::move(path));
  }
  return paths;
}

nlohmann::json FigureSpecJson() {
  return {{"extremal", PanelsJson(ExtremalFigurePanels())},
          {"sweep", PanelsJson(SweepFigurePanels())},
          {"sweep_leg_paths", kSweepLegPaths},
          {"sample_colors",
           std::vector<std::string>(std::begin(kSampleColors), std::end(kSampleColors))},
          {"style",
           {{"box_color", kBoxColor},
            {"s1_color", kS1Color},
            {"s2_color", kS2Color},
            {"boundary_arc_color", kBoundaryArcColor},
            {"boundary_arc_width", kBoundaryArcWidth},
            {"conjugate_time_color", kConjugateTimeColor},
            {"start_label", kStartLabel},
            {"end_label", kEndLabel},
            {"boundary_arc_label", kBoundaryArcLabel},
            {"conjugate_time_label", kConjugateTimeLabel},
            {"box_label", kBoxLabel},
            {"s1_label", kS1Label},
            {"fold_label", kFoldLabel},
            {"branch_point_label", kBranchPointLabel},
            {"s2_label", kS2Label},
            {"s1_offset", core::kS1Angle}}}};
}

}  // namespace nauplius::shooting
