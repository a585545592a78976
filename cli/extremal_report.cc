#include "nauplius/cli/extremal_report.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>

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

// The trajectory rows with a last column: 1 on a boundary arc, 0 on an interior one.
std::string FigureData(const shooting::Extremal& extremal) {
  const shooting::TrajectoryTable table = shooting::Trajectory(extremal);
  std::string data;
  for (const auto& row : table.rows) {
    for (std::size_t i = 0; i < row.size(); ++i)
      data += fmt::format("{}{:.12g}", i ? "," : "", row[i]);
    const int arc = static_cast<int>(row.back());
    const bool boundary =
        extremal.structure.arcs[std::size_t(arc)].kind == shooting::ArcKind::kBoundary;
    data += boundary ? ",1\n" : ",0\n";
  }
  return data;
}

std::string PanelScript(double t1_low, double t1_high, double t2_low, double t2_high) {
  // Columns: 1 t, 2 x, 3 y, 4 phi, 5 theta1, 6 theta2, 12 u1, 13 u2, 15 on a boundary arc.
  std::string s;
  s += "set title 'xy path'\nset xlabel 'x'\nset ylabel 'y'\nset size ratio -1\n";
  s += "plot @DATA0@ using 2:3 with lines lw 2\n";
  s += "set size noratio\nset title 'phi(t)'\nset xlabel 't'\nset ylabel 'phi'\n";
  s += "plot @DATA0@ using 1:4 with lines lw 2\n";
  s += "set title 'theta plane: box, S1 (dashed), S2 (dotted), boundary arcs red'\n";
  s += "set xlabel 'theta1'\nset ylabel 'theta2'\nset size ratio -1\n";
  s += "set object 1 rect from 0,pi to pi,2*pi fs empty border lc rgb 'black' lw 2\n";
  s += fmt::format("set xrange [{}:{}]\nset yrange [{}:{}]\n", t1_low - 0.3, t1_high + 0.3,
                   t2_low - 0.3, t2_high + 0.3);
  s += fmt::format("s1 = {:.17g}\n", 2.0 * std::atan(2.0));
  s += "plot for [k=-3:3] x+2*pi*k lc rgb 'gray' dt 3, for [k=-3:3] x+s1+2*pi*k lc rgb 'red' "
       "dt 2, for [k=-3:3] x-s1+2*pi*k lc rgb 'red' dt 2, @DATA0@ using 5:6 with lines lw 2 lc "
       "rgb 'blue', @DATA0@ using 5:($15 > 0 ? $6 : 1/0) with points pt 7 ps 0.6 lc rgb 'red'\n";
  s += "unset object 1\nset autoscale\nset size noratio\n";
  s += "set title 'theta1(t)'\nset xlabel 't'\nset ylabel 'theta1'\n";
  s += "plot @DATA0@ using 1:5 with lines lw 2, @DATA0@ using 1:($15 > 0 ? $5 : 1/0) with "
       "points pt 7 ps 0.6 lc rgb 'red', 0 dt 2 lc rgb 'black', pi dt 2 lc rgb 'black'\n";
  s += "set title 'theta2(t)'\nset ylabel 'theta2'\n";
  s += "plot @DATA0@ using 1:6 with lines lw 2, @DATA0@ using 1:($15 > 0 ? $6 : 1/0) with "
       "points pt 7 ps 0.6 lc rgb 'red', pi dt 2 lc rgb 'black', 2*pi dt 2 lc rgb 'black'\n";
  s += "set title 'controls u1 (blue), u2 (red)'\nset ylabel 'u'\n";
  s += "plot @DATA0@ using 1:12 with lines lw 2 lc rgb 'blue', @DATA0@ using 1:13 with lines "
       "lw 2 lc rgb 'red'\n";
  return s;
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
                  const shooting::Extremal& extremal) {
  const std::string terminal = GnuplotTerminal(path, 1500, 900);
  constexpr double kPi = std::numbers::pi;
  double t1_low = 0.0, t1_high = kPi, t2_low = kPi, t2_high = 2 * kPi;
  for (const auto& z : extremal.verification.states) {
    t1_low = std::min(t1_low, z[3]);
    t1_high = std::max(t1_high, z[3]);
    t2_low = std::min(t2_low, z[4]);
    t2_high = std::max(t2_high, z[4]);
  }
  std::string script = "set terminal " + terminal + "\nset output @OUTPUT@\n";
  script += "set datafile separator ','\nset key off\nset grid\n";
  // The title is user text: quoted like a path.
  script += "set multiplot layout 2,3 title " +
            GnuplotQuoted(fmt::format("{}   E = {:.8g}   {}", spec.bc_text, extremal.energy(),
                                      extremal.converged() ? "converged" : "NOT converged")) +
            "\n";
  script += PanelScript(t1_low, t1_high, t2_low, t2_high);
  script += "unset multiplot\n";
  RenderGnuplot(path, script, {FigureData(extremal)});
}

}  // namespace nauplius::cli
