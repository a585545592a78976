#include "nauplius/cli/extremal_report.h"

#include <fmt/format.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <stdexcept>

#include "nauplius/cli/command_support.h"
#include "nauplius/shooting/io/csv_table.h"
#include "nauplius/hamiltonian/normal_hamiltonian.h"

namespace nauplius::cli {

namespace {

// The verification's samples, one row per distinct time: t, z (10), u1, u2.
std::vector<std::vector<double>> TrajectoryRows(const shooting::Extremal& extremal) {
  const hamiltonian::NormalHamiltonian h(core::SwimmerModel{2});
  std::vector<std::vector<double>> rows;
  const auto& v = extremal.verification;
  for (std::size_t i = 0; i < v.times.size(); ++i) {
    if (!rows.empty() && v.times[i] <= rows.back()[0]) continue;
    std::vector<double> row = {v.times[i]};
    row.insert(row.end(), v.states[i].data(), v.states[i].data() + 10);
    double u[2];
    h.Controls(v.states[i].data(), u);
    row.push_back(u[0]);
    row.push_back(u[1]);
    rows.push_back(std::move(row));
  }
  return rows;
}

}  // namespace

nlohmann::json ExtremalJson(const ResolvedProblem& problem, const shooting::Extremal& extremal,
                            bool with_nodes) {
  const auto& v = extremal.verification;
  const auto& nodes = extremal.nodes;
  nlohmann::json doc;
  doc["converged"] = v.converged;
  doc["energy"] = v.energy;
  doc["residual"] = v.residual;
  doc["H_drift"] = v.hamiltonian_drift;
  doc["box_violation"] = v.box_violation;
  doc["q0"] = JsonArray(nodes.col(0).head(5));
  doc["qT"] = JsonArray(nodes.col(nodes.cols() - 1).head(5));
  doc["p0"] = JsonArray(nodes.col(0).tail(5));
  doc["T"] = problem.problem.horizon;
  doc["bc"] = problem.bc_text;
  if (with_nodes) {
    nlohmann::json list = nlohmann::json::array();
    for (Eigen::Index k = 0; k < nodes.cols(); ++k) {
      nlohmann::json node = {problem.problem.node_time(static_cast<int>(k))};
      for (int i = 0; i < 10; ++i) node.push_back(nodes(i, k));
      list.push_back(node);
    }
    doc["nodes"] = list;
  }
  doc["verification"] = {
      {"rtol", shooting::kVerificationRtol},
      {"atol", shooting::kVerificationAtol},
      {"residual_tolerance", shooting::kVerifiedResidual},
      {"H_drift_tolerance", shooting::kVerifiedHamiltonianDrift},
      {"box_tolerance", problem.box ? nlohmann::json(shooting::kBoxTolerance) : nlohmann::json()},
      {"continuity_residual", v.continuity_residual},
      {"boundary_residual", v.boundary_residual},
      {"transversality_residual", v.transversality_residual},
      {"worst_equation", v.worst_equation},
      {"H", v.hamiltonian},
      {"energy_quadrature", v.energy_quadrature},
      {"unmet", v.unmet}};
  doc["solve"] = {{"segments", problem.problem.segments},
                  {"iterations", extremal.solve.iterations},
                  {"integrations", extremal.solve.integrations},
                  {"seconds", extremal.solve.seconds},
                  {"final_residual", extremal.solve.final_residual},
                  {"message", extremal.solve.message},
                  {"gauges", extremal.gauges.why},
                  {"phase_condition", extremal.gauges.time_shift_phase}};
  return doc;
}

void PrintExtremal(std::ostream& out, const ResolvedProblem& problem,
                   const shooting::Extremal& extremal) {
  const auto& v = extremal.verification;
  const auto& n = extremal.nodes;
  out << fmt::format(
      "{}: energy {:.10g}{}\n", v.converged ? "converged" : "NOT converged", v.energy,
      problem.paper_energy
          ? fmt::format(
                "   (paper {:g}{})", *problem.paper_energy,
                problem.peer_energy ? fmt::format(", peers {:g}", *problem.peer_energy) : "")
          : "");
  out << fmt::format(
      "  re-verified at rtol {:g}: residual {:.2e} (worst: {}), H drift {:.2e}, "
      "energy by quadrature {:.10g}, box violation {:.3g}\n",
      shooting::kVerificationRtol, v.residual, v.worst_equation, v.hamiltonian_drift,
      v.energy_quadrature, v.box_violation);
  out << fmt::format("  q(0) = ({:.8g}, {:.8g}, {:.8g}, {:.8g}, {:.8g})\n", n(0, 0), n(1, 0),
                     n(2, 0), n(3, 0), n(4, 0));
  out << fmt::format("  p(0) = ({:.8g}, {:.8g}, {:.8g}, {:.8g}, {:.8g})\n", n(5, 0), n(6, 0),
                     n(7, 0), n(8, 0), n(9, 0));
  const Eigen::Index last = n.cols() - 1;
  out << fmt::format("  q(T) = ({:.8g}, {:.8g}, {:.8g}, {:.8g}, {:.8g})\n", n(0, last), n(1, last),
                     n(2, last), n(3, last), n(4, last));
  for (const auto& why : v.unmet) out << "  not met: " << why << '\n';
}

void WriteTrajectoryCsv(const std::string& path, const shooting::Extremal& extremal) {
  shooting::WriteCsv(path,
           {"t", "x", "y", "phi", "theta1", "theta2", "px", "py", "pphi", "ptheta1", "ptheta2",
            "u1", "u2"},
           TrajectoryRows(extremal));
}

void PlotExtremal(const std::string& path, const ResolvedProblem& problem,
                  const shooting::Extremal& extremal) {
  const std::string extension = std::filesystem::path(path).extension().string();
  std::string terminal;
  if (extension == ".png") {
    terminal = "pngcairo size 1500,900 font ',10'";
  } else if (extension == ".svg") {
    terminal = "svg size 1500,900 font ',10'";
  } else {
    throw std::invalid_argument("--plot FILE must end in .png or .svg, got '" + path + "'");
  }
  const std::string data = path + ".data.tmp", script = path + ".gp.tmp";
  const auto rows = TrajectoryRows(extremal);
  shooting::WriteCsv(data,
           {"t", "x", "y", "phi", "theta1", "theta2", "px", "py", "pphi", "ptheta1", "ptheta2",
            "u1", "u2"},
           rows);
  // θ-plane range: the box and the whole path, with a margin.
  constexpr double kPi = std::numbers::pi;
  double t1_low = 0.0, t1_high = kPi, t2_low = kPi, t2_high = 2 * kPi;
  for (const auto& row : rows) {
    t1_low = std::min(t1_low, row[4]);
    t1_high = std::max(t1_high, row[4]);
    t2_low = std::min(t2_low, row[5]);
    t2_high = std::max(t2_high, row[5]);
  }
  const double s1 = 2.0 * std::atan(2.0);
  std::ofstream gp(script);
  gp << "set terminal " << terminal << "\n"
     << "set output '" << path << "'\n"
     << "set datafile separator ','\n"
     << "set key off\nset grid\n"
     << fmt::format("set multiplot layout 2,3 title \"{}   E = {:.8g}   {}\"\n", problem.bc_text,
                    extremal.energy(), extremal.converged() ? "converged" : "NOT converged")
     << "set title 'xy path'\nset xlabel 'x'\nset ylabel 'y'\nset size ratio -1\n"
     << "plot '" << data << "' every ::1 using 2:3 with lines lw 2\n"
     << "set size noratio\n"
     << "set title 'phi(t)'\nset xlabel 't'\nset ylabel 'phi'\n"
     << "plot '" << data << "' every ::1 using 1:4 with lines lw 2\n"
     << "set title 'theta plane: box, S1 (dashed), S2 (dotted)'\n"
     << "set xlabel 'theta1'\nset ylabel 'theta2'\nset size ratio -1\n"
     << "set object 1 rect from 0,pi to pi,2*pi fs empty border lc rgb 'black' lw 2\n"
     << fmt::format("set xrange [{}:{}]\nset yrange [{}:{}]\n", t1_low - 0.3, t1_high + 0.3,
                    t2_low - 0.3, t2_high + 0.3)
     << fmt::format("s1 = {:.17g}\n", s1)
     << "plot for [k=-3:3] x+2*pi*k lc rgb 'gray' dt 3, "
        "for [k=-3:3] x+s1+2*pi*k lc rgb 'red' dt 2, for [k=-3:3] x-s1+2*pi*k lc rgb 'red' dt 2, '"
     << data << "' every ::1 using 5:6 with lines lw 2 lc rgb 'blue'\n"
     << "unset object 1\nset autoscale\nset size noratio\n"
     << "set title 'theta1(t)'\nset xlabel 't'\nset ylabel 'theta1'\n"
     << "plot '" << data
     << "' every ::1 using 1:5 with lines lw 2, 0 dt 2 lc rgb 'black', pi dt 2 lc rgb 'black'\n"
     << "set title 'theta2(t)'\nset ylabel 'theta2'\n"
     << "plot '" << data
     << "' every ::1 using 1:6 with lines lw 2, pi dt 2 lc rgb 'black', 2*pi dt 2 lc rgb 'black'\n"
     << "set title 'controls u1 (blue), u2 (red)'\nset ylabel 'u'\n"
     << "plot '" << data
     << "' every ::1 using 1:12 with lines lw 2 lc rgb 'blue', '' every ::1 using 1:13 with lines "
        "lw 2 lc rgb 'red'\n"
     << "unset multiplot\n";
  gp.close();
  const std::string command = "gnuplot '" + script + "' 2>&1";
  FILE* pipe = popen(command.c_str(), "r");
  std::string output;
  int status = -1;
  if (pipe) {
    char buffer[256];
    while (fgets(buffer, sizeof buffer, pipe)) output += buffer;
    status = pclose(pipe);
  }
  std::filesystem::remove(data);
  std::filesystem::remove(script);
  if (status != 0) {
    for (char& c : output) {
      if (c == '\n') c = ' ';
    }
    throw std::invalid_argument("gnuplot failed for --plot '" + path +
                                "' (is gnuplot-nox installed?): " + output.substr(0, 200));
  }
}

}  // namespace nauplius::cli
