// The library's stage-wise interior point against Ipopt on the same transcription
// (benchmarks/README.md, "interior point"; docs/interior_point.md): nine box problems (the
// rotation row, the three strokes of the box-search issue, five families of the box tests), each
// from twelve loop starts (1–3 laps in both senses, radii 0.4 and 0.8 about the box centre) at
// N = --intervals (100). Per solver: how many solves converge, the median time per solve, and per
// problem the lowest energy each found and how many starts reach the lowest of both (within
// 0.1 %). Then both solvers' throughput on two threads (Ipopt's Debian build serializes its
// solves in one process; the library's run in parallel).
//
//   interior_point_benchmark [--intervals 100] [--only K]
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <numbers>
#include <string>
#include <vector>

#include "nauplius/core/heap_reuse.h"
#include "nauplius/core/thread_pool.h"
#include "nauplius/shooting/search/direct_transcription.h"

namespace {

using namespace nauplius::shooting;
constexpr double kPi = std::numbers::pi;

const std::vector<std::string> kProblems = {
    "phi(0)=0, phi(T)=pi",
    "x(T)=0.1, y(T)=0.9, phi(T)=0, stroke",
    "x(T)=0.7, y(T)=0.1, phi(0)=0, stroke",
    "x(T)=0.2, y(T)=0.6, phi(0)=0.5, phi(T)=0.5, theta1(0)=1, theta2(0)=4.5",
    "x(T)=0.3, y(T)=0, phi(0)=0, phi(T)=2.6",
    "phi(0)=0, phi(T)=3, theta1(0)=0.5, theta2(0)=4",
    "x(T)=0, y(T)=0.5, stroke, phi(T)=phi(0)+2.4",
    "x(T)=0.6, y(T)=0.05, phi(T)=phi(0), stroke",
    "x(T)=0.2, y(T)=0, phi(0)=0, phi(T)=0, theta1(0)=1, theta2(0)=5, theta1(T)=2, theta2(T)=4",
};

struct Start {
  double laps, radius;
};
std::vector<Start> Starts() {
  std::vector<Start> starts;
  for (double laps : {1.0, 2.0, 3.0}) {
    for (double sense : {1.0, -1.0}) {
      for (double radius : {0.4, 0.8}) starts.push_back({sense * laps, radius});
    }
  }
  return starts;
}

Eigen::MatrixXd Loop(const Start& s, int n) {
  Eigen::MatrixXd theta(2, n + 1);
  for (int k = 0; k <= n; ++k) {
    const double a = 2 * kPi * s.laps * k / n;
    theta(0, k) = kPi / 2 + s.radius * std::cos(a);
    theta(1, k) = 3 * kPi / 2 + s.radius * std::sin(a);
  }
  return theta;
}

double Seconds(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

double Median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

struct Outcome {
  double seconds = 0.0, energy = std::numeric_limits<double>::infinity();
  int iterations = 0;
  bool converged = false;
  std::string termination;
};

Outcome Solve(const std::string& bc, const Start& start, DirectMethod method, int n) {
  const ShootingProblem problem{BoundaryConditions::Parse(bc)};
  DirectOptions options;
  options.method = method;
  options.box = true;
  options.intervals = n;
  options.max_iterations = 1000;
  const auto started = std::chrono::steady_clock::now();
  const DirectSolution s = SolveDirect(problem, Loop(start, n), Eigen::Vector3d::Zero(), options);
  Outcome o;
  o.seconds = Seconds(started);
  o.iterations = s.iterations;
  o.converged = s.converged;
  o.termination = DirectTerminationName(s.termination);
  if (s.converged) o.energy = s.energy;
  return o;
}

}  // namespace

int main(int argc, char** argv) {
  nauplius::core::KeepFreedMemoryForReuse();
  int intervals = 100, only = -1;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string flag = argv[i];
    if (flag == "--intervals") intervals = std::atoi(argv[i + 1]);
    if (flag == "--only") only = std::atoi(argv[i + 1]);
  }
  const std::vector<Start> starts = Starts();
  const DirectMethod methods[2] = {DirectMethod::kInteriorPoint, DirectMethod::kIpopt};
  const char* names[2] = {"own", "Ipopt"};
  std::vector<double> times[2];
  int converged[2] = {0, 0}, reached[2] = {0, 0}, lowest_found[2] = {0, 0}, solves = 0;
  std::map<std::string, int> failures[2];
  std::printf("N = %d, %zu starts per problem\n%-86s | %-26s | %-26s\n", intervals, starts.size(),
              "problem", "own: lowest, converged, at it", "Ipopt: lowest, converged, at it");
  for (std::size_t p = 0; p < kProblems.size(); ++p) {
    if (only >= 0 && static_cast<int>(p) != only) continue;
    std::vector<Outcome> outcomes[2];
    for (const Start& s : starts) {
      for (int m = 0; m < 2; ++m)
        outcomes[m].push_back(Solve(kProblems[p], s, methods[m], intervals));
    }
    double lowest[2], best = std::numeric_limits<double>::infinity();
    for (int m = 0; m < 2; ++m) {
      lowest[m] = std::numeric_limits<double>::infinity();
      for (const Outcome& o : outcomes[m]) lowest[m] = std::min(lowest[m], o.energy);
      best = std::min(best, lowest[m]);
    }
    std::string line[2];
    for (int m = 0; m < 2; ++m) {
      int ok = 0, at = 0;
      for (const Outcome& o : outcomes[m]) {
        ok += o.converged;
        at += o.energy <= best * (1 + 1e-3);
        times[m].push_back(o.seconds);
      }
      converged[m] += ok;
      reached[m] += at;
      lowest_found[m] += lowest[m] <= best * (1 + 1e-3);
      line[m] = fmt::format("{:10.5f} {:2d}/{:2d} {:2d}", lowest[m], ok, int(starts.size()), at);
      for (const Outcome& o : outcomes[m]) {
        if (!o.converged) failures[m][o.termination] += 1;
      }
    }
    solves += static_cast<int>(starts.size());
    std::printf("%-86s | %-26s | %-26s\n", kProblems[p].c_str(), line[0].c_str(), line[1].c_str());
    std::fflush(stdout);
  }
  for (int m = 0; m < 2; ++m) {
    double total = 0.0;
    for (double t : times[m]) total += t;
    std::printf(
        "%-5s: %d/%d solves converged, %d reach the lowest of both, lowest found on %d problems; "
        "median %.3f s per solve, %.1f s in all\n",
        names[m], converged[m], solves, reached[m], lowest_found[m], Median(times[m]), total);
    for (const auto& [why, count] : failures[m])
      std::printf("       %d × %s\n", count, why.c_str());
  }
  // Throughput: the first problem's starts two at a time on two threads.
  for (int m = 0; m < 2; ++m) {
    const auto started = std::chrono::steady_clock::now();
    nauplius::core::ParallelFor(static_cast<int>(starts.size()), 2, [&](int i) {
      Solve(kProblems[only >= 0 ? only : 0], starts[i], methods[m], intervals);
    });
    std::printf("%-5s: one problem's %zu starts on two threads: %.3f s\n", names[m], starts.size(),
                Seconds(started));
  }
  return 0;
}
