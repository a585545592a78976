#include "nauplius/cli/extremal_report.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "nauplius/cli/gnuplot.h"
#include "nauplius/shooting/io/csv_table.h"
#include "nauplius/shooting/io/result_json.h"

namespace nauplius::cli {

namespace {

std::string Vector5(const shooting::Nodes& nodes, Eigen::Index column, int offset) {
  return fmt::format("({:.17g}, {:.17g}, {:.17g}, {:.17g}, {:.17g})", nodes(offset, column),
                     nodes(offset + 1, column), nodes(offset + 2, column),
                     nodes(offset + 3, column), nodes(offset + 4, column));
}

// The trajectory rows with a last column: 0 on an interior arc, 1 + the resting leg (1 or 2)
// on a boundary arc.
std::string FigureData(const shooting::TrajectoryTable& table, const shooting::Extremal& extremal) {
  std::string data;
  for (const auto& row : table.rows) {
    for (std::size_t i = 0; i < row.size(); ++i)
      data += fmt::format("{}{:.12g}", i ? "," : "", row[i]);
    const int arc = static_cast<int>(row.back());
    const shooting::Arc& on = extremal.structure.arcs[std::size_t(arc)];
    data +=
        on.kind == shooting::ArcKind::kBoundary ? fmt::format(",{}\n", on.face.leg + 1) : ",0\n";
  }
  return data;
}

// Column numbers (from 1) of FigureData's rows: the trajectory table's, then the boundary flag.
class FigureColumns {
 public:
  explicit FigureColumns(std::vector<std::string> header) : header_(std::move(header)) {}
  int operator[](const std::string& name) const {
    const auto at = std::find(header_.begin(), header_.end(), name);
    if (at == header_.end()) throw std::logic_error("figure column '" + name + "' unknown");
    return int(at - header_.begin()) + 1;
  }
  int boundary_flag() const { return int(header_.size()) + 1; }

 private:
  std::vector<std::string> header_;
};

// Whether the panel's boundary-arc overlay has samples: resting_legs has bit i set when leg
// i + 1 rests on some boundary arc.
bool ShowsBoundaryArcs(shooting::FigureArcs arcs, unsigned resting_legs) {
  switch (arcs) {
    case shooting::FigureArcs::kNone:
      return false;
    case shooting::FigureArcs::kLeg1:
      return (resting_legs & 1u) != 0;
    case shooting::FigureArcs::kLeg2:
      return (resting_legs & 2u) != 0;
    case shooting::FigureArcs::kEitherLeg:
      return resting_legs != 0;
  }
  return false;
}

// Each overlay of a panel that has one: the samples on boundary arcs (thick, under the
// curves; only when there are some, so that the key names no arc that is not drawn), the box
// and singular lines, the box's faces as levels.
void AddOverlays(const shooting::FigurePanel& panel, const FigureColumns& columns, int x,
                 unsigned resting_legs, std::vector<std::string>& elements) {
  bool named = false;
  const char* on_arc = panel.boundary_arcs == shooting::FigureArcs::kLeg1   ? "== 1"
                       : panel.boundary_arcs == shooting::FigureArcs::kLeg2 ? "== 2"
                                                                            : "> 0";
  for (const shooting::FigureCurve& c : panel.curves) {
    if (!ShowsBoundaryArcs(panel.boundary_arcs, resting_legs) || c.right_axis) continue;
    elements.push_back(fmt::format(
        "@DATA0@ using {}:(${} {} ? ${} : 1/0) with lines lw {:g} lc rgb '{}' title {}", x,
        columns.boundary_flag(), on_arc, columns[c.column], shooting::kBoundaryArcWidth,
        shooting::kBoundaryArcColor, named ? "''" : GnuplotQuoted(shooting::kBoundaryArcLabel)));
    named = true;
  }
  if (panel.leg_box) elements.push_back(LegBoxLines());
  for (std::size_t i = 0; i < panel.levels.size(); ++i) {
    elements.push_back(fmt::format("{:.17g} lc rgb '{}' dt 2 title {}", panel.levels[i],
                                   shooting::kBoxColor,
                                   i ? "''" : GnuplotQuoted(shooting::kBoxLabel)));
  }
}

// The set-up and `plot` command of one panel of figure_spec.h over FigureData (`rows`
// samples): overlays, the curves, start and end on the first curve, conjugate times.
std::string PanelPlot(const shooting::FigurePanel& panel, const FigureColumns& columns,
                      std::size_t rows, unsigned resting_legs,
                      const std::vector<double>& conjugate_times) {
  const int x = columns[panel.x_column];
  std::string s = PanelSetup(panel);
  std::vector<std::string> elements;
  AddOverlays(panel, columns, x, resting_legs, elements);
  for (const shooting::FigureCurve& c : panel.curves) {
    elements.push_back(
        fmt::format("@DATA0@ using {}:{} with lines lw 2 lc rgb '{}' dt {} axes "
                    "x1y{} title {}",
                    x, columns[c.column], c.color, c.dashed ? 2 : 1, c.right_axis ? 2 : 1,
                    GnuplotQuoted(c.label)));
  }
  if (panel.start_end_markers && !panel.curves.empty() && rows > 0) {
    const int y = columns[panel.curves.front().column];
    elements.push_back(fmt::format(
        "@DATA0@ every ::0::0 using {0}:{1} with points pt 7 ps 1.5 lc rgb 'black' title {2}, "
        "@DATA0@ every ::{3}::{3} using {0}:{1} with points pt 5 ps 1.5 lc rgb 'black' title {4}",
        x, y, GnuplotQuoted(shooting::kStartLabel), rows - 1, GnuplotQuoted(shooting::kEndLabel)));
  }
  if (panel.conjugate_times && !conjugate_times.empty()) {
    for (double t : conjugate_times) {
      s += fmt::format(
          "set arrow from first {0:.17g}, graph 0 to first {0:.17g}, graph 1 nohead lc rgb '{1}' "
          "dt 4 lw 1.5\n",
          t, shooting::kConjugateTimeColor);
    }
    elements.push_back(fmt::format("NaN with lines lc rgb '{}' dt 4 lw 1.5 title {}",
                                   shooting::kConjugateTimeColor,
                                   GnuplotQuoted(shooting::kConjugateTimeLabel)));
  }
  s += "plot";
  for (std::size_t i = 0; i < elements.size(); ++i) s += (i ? ", " : " ") + elements[i];
  return s + "\n" + PanelReset();
}

}  // namespace

void PrintExtremal(std::ostream& out, const shooting::ProblemSpec& spec,
                   const shooting::Extremal& extremal) {
  const auto& v = extremal.verification;
  const auto& n = extremal.nodes;
  std::string reference;
  if (spec.paper_energy) {
    reference = fmt::format("   (paper {:g}{})", *spec.paper_energy,
                            spec.peer_energy ? fmt::format(", peers {:g}", *spec.peer_energy) : "");
  }
  out << fmt::format("{}: energy {:.10g}{}\n", v.converged ? "converged" : "NOT converged",
                     v.energy, reference);
  out << fmt::format(
      "  re-verified at rtol {:g}: residual {:.2e} (worst: {}), H drift {:.2e}, "
      "energy by quadrature {:.10g}, box violation {:.3g}\n",
      v.rtol, v.residual, v.worst_equation, v.hamiltonian_drift, v.energy_quadrature,
      v.box_violation);
  out << "  q(0) = " << Vector5(n, 0, 0) << '\n';
  out << "  p(0) = " << Vector5(n, 0, 5) << '\n';
  out << "  q(T) = " << Vector5(n, n.cols() - 1, 0) << '\n';
  const shooting::ArcStructure& s = extremal.structure;
  if (!s.unconstrained()) {
    for (int a = 0; a < s.arc_count(); ++a) {
      const double t0 = s.arc_start(a, spec.problem.horizon),
                   t1 = s.arc_end(a, spec.problem.horizon);
      out << fmt::format("  arc {}: {:<20} t in [{:.10g}, {:.10g}]\n", a + 1,
                         s.arcs[a].kind == shooting::ArcKind::kInterior
                             ? std::string("interior")
                             : "boundary " + s.arcs[a].face.name(),
                         t0, t1);
    }
    for (const auto& m : v.arc_multipliers) {
      out << fmt::format("  multiplier on {} (t in [{:.6g}, {:.6g}]): eta in [{:.4g}, {:.4g}]\n",
                         m.face.name(), m.t0, m.t1, m.eta_min, m.eta_max);
    }
    for (const auto& m : v.endpoint_multipliers) {
      out << fmt::format("  endpoint multiplier of {} at t = {}: {:.6g}\n", m.face.name(),
                         m.at_end ? "T" : "0", m.value);
    }
  }
  for (const auto& why : v.unmet) out << "  not met: " << why.message << '\n';
}

void WriteTrajectoryCsv(const std::string& path, const shooting::Extremal& extremal) {
  const shooting::TrajectoryTable table = shooting::Trajectory(extremal);
  shooting::WriteCsv(path, table.header, table.rows);
}

void PlotExtremal(const std::string& path, const shooting::ProblemSpec& spec,
                  const shooting::Extremal& extremal, const std::vector<double>& conjugate_times) {
  const std::string terminal = GnuplotTerminal(path, 1500, 1000);
  constexpr double kPi = std::numbers::pi;
  double t1_low = 0.0, t1_high = kPi, t2_low = kPi, t2_high = 2 * kPi;
  for (const auto& z : extremal.verification.states) {
    t1_low = std::min(t1_low, z[3]);
    t1_high = std::max(t1_high, z[3]);
    t2_low = std::min(t2_low, z[4]);
    t2_high = std::max(t2_high, z[4]);
  }
  std::vector<double> shown;  // conjugate times inside the horizon
  for (double t : conjugate_times) {
    if (t > 0.0 && t <= spec.problem.horizon) shown.push_back(t);
  }
  const shooting::TrajectoryTable table = shooting::Trajectory(extremal);
  const FigureColumns columns(table.header);
  unsigned resting_legs = 0;
  for (const shooting::Arc& arc : extremal.structure.arcs) {
    if (arc.kind == shooting::ArcKind::kBoundary) resting_legs |= 1u << arc.face.leg;
  }
  std::string script = "set terminal " + terminal + "\nset output @OUTPUT@\nset encoding utf8\n";
  script += "set datafile separator ','\nset grid\n";
  // The title is user text: quoted like a path.
  script += "set multiplot layout 2,3 title " +
            GnuplotQuoted(fmt::format("{}   E = {:.8g}   {}", spec.bc_text, extremal.energy(),
                                      extremal.converged() ? "converged" : "NOT converged")) +
            " noenhanced\n";
  for (const shooting::FigurePanel& panel : shooting::ExtremalFigurePanels()) {
    if (panel.leg_box) {
      script += fmt::format("set xrange [{}:{}]\nset yrange [{}:{}]\n", t1_low - 0.3, t1_high + 0.3,
                            t2_low - 0.3, t2_high + 0.3);
    }
    script += PanelPlot(panel, columns, table.rows.size(), resting_legs, shown);
  }
  script += "unset multiplot\n";
  RenderGnuplot(path, script, {FigureData(table, extremal)});
}

}  // namespace nauplius::cli
