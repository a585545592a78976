// The global search from a cold start (issue targets): the rows of docs/model.md §8 against the
// peers' and the paper's values, rotation-only problems against the closed form, and other BC
// families — fixed φ(0), fixed φ(T), coupled, free, at targets not in the table — against an
// independent estimate: the direct method on fine grids, Richardson-extrapolated.
#include "nauplius/shooting/search/global_search.h"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <mutex>
#include <numbers>
#include <random>
#include <set>

#include "nauplius/shooting/search/direct_transcription.h"

namespace nauplius::shooting {
namespace {

constexpr double kPi = std::numbers::pi;

GlobalSearchResult Search(const std::string& bc, bool box, unsigned seed = 1) {
  ShootingProblem problem{BoundaryConditions::Parse(bc)};
  GlobalSearchOptions options;
  options.seed = seed;
  options.extremal.verification.require_box = box;
  return FindExtremals(problem, options);
}

TEST(GlobalSearchTest, RowAMatchesPeers) {
  const GlobalSearchResult r = Search("x(T)=0.1, y(T)=0.1, stroke", true);
  ASSERT_FALSE(r.extremals.empty());
  EXPECT_NEAR(r.extremals.front().energy(), 3.86826, 1e-5);  // docs/model.md §8: three peers agree
  EXPECT_LE(r.extremals.front().verification.box_violation, kBoxTolerance);
}

TEST(GlobalSearchTest, RowsDIJWithinThePaperValuesInsideTheBox) {
  // Issue target: ≤ the paper's (Bocop) value × 1.005, inside the box.
  for (const auto& [bc, paper] : {std::pair{"x(T)=0.8, y(T)=0.8, phi(T)=phi(0)", 1.895},
                                  std::pair{"x(T)=0, y(T)=0.5, phi(T)=phi(0)", 0.319},
                                  std::pair{"x(T)=0, y(T)=0.5", 0.319}}) {
    const GlobalSearchResult r = Search(bc, true);
    ASSERT_FALSE(r.extremals.empty()) << bc;
    EXPECT_LE(r.extremals.front().energy(), paper * 1.005) << bc;
    EXPECT_TRUE(r.extremals.front().converged()) << bc;
  }
}

TEST(GlobalSearchTest, ElasticaBelowThePapersLocalMinimum) {
  // Issue target: converged inside the box with E ≤ 45.2 (peers 45.1266; paper 54.311).
  const GlobalSearchResult r = Search("x(T)=0.1, y(T)=0.5, phi(T)=phi(0), stroke", true);
  ASSERT_FALSE(r.extremals.empty());
  EXPECT_LE(r.extremals.front().energy(), 45.2);
  EXPECT_LE(r.extremals.front().verification.box_violation, kBoxTolerance);
}

TEST(GlobalSearchTest, RotationOnlyMatchesClosedForm) {
  // No box: E = 9Δφ²/(4π) along the diagonal (docs/model.md §8), for values not in the table.
  for (double v : {0.7, 2.0}) {
    const GlobalSearchResult r = Search("phi(0)=0, phi(T)=" + std::to_string(v), false);
    ASSERT_FALSE(r.extremals.empty()) << v;
    EXPECT_NEAR(r.extremals.front().energy(), 9 * v * v / (4 * kPi), 1e-8 * (9 * v * v / (4 * kPi)))
        << v;
  }
}

// The optimum of the direct discretization on a fine grid, warm-started from the extremal's
// legs (to stay in its basin), at N and 2N intervals; the O(h²) error is extrapolated away.
double ExtrapolatedDirectEnergy(const ShootingProblem& problem, const Extremal& extremal,
                                int coarse = 80, DirectMethod method = DirectMethod::kSqp) {
  double energies[2];
  for (int level = 0; level < 2; ++level) {
    const int n = coarse * (level + 1);
    Eigen::MatrixXd theta(2, n + 1);
    const auto& v = extremal.verification;
    std::size_t i = 0;
    for (int k = 0; k <= n; ++k) {
      const double t = problem.horizon * k / n;
      while (i + 1 < v.times.size() && v.times[i + 1] <= t) ++i;
      theta.col(k) = v.states[i].segment<2>(3);
    }
    DirectOptions options{n};
    options.method = method;
    options.max_iterations = method == DirectMethod::kSqp ? options.max_iterations : 1000;
    const DirectSolution d = SolveDirect(problem, theta, extremal.nodes.col(0).head<3>(), options);
    EXPECT_TRUE(d.feasible) << n;
    energies[level] = d.energy;
  }
  return (4.0 * energies[1] - energies[0]) / 3.0;
}

class GlobalSearchFamilyTest : public ::testing::TestWithParam<std::string> {};

TEST_P(GlobalSearchFamilyTest, AgreesWithExtrapolatedDirectMethod) {
  ShootingProblem problem{BoundaryConditions::Parse(GetParam())};
  const GlobalSearchResult r = FindExtremals(problem, GlobalSearchOptions{});
  ASSERT_FALSE(r.extremals.empty()) << GetParam();
  const Extremal& best = r.extremals.front();
  ASSERT_TRUE(best.converged());
  // Extrapolation from N = 80, 160 leaves an O(h⁴) remainder ~1e-5 relative; bound 2e-4.
  EXPECT_NEAR(best.energy(), ExtrapolatedDirectEnergy(problem, best), 2e-4 * best.energy())
      << GetParam();
}

INSTANTIATE_TEST_SUITE_P(
    Families, GlobalSearchFamilyTest,
    ::testing::Values("x(T)=0.2, y(T)=-0.1, stroke",                    // φ free, stroke
                      "x(T)=0.1, y(T)=0.1, stroke, phi(T)=phi(0)+0.3",  // coupled, stroke
                      "x(T)=0.4, y(T)=-0.2, phi(0)=0",                  // φ(0) fixed
                      "x(T)=0.4, y(T)=-0.2, phi(T)=0",                  // φ(T) fixed
                      "x(T)=-0.3, y(T)=0.6, phi(0)=0, phi(T)=0",        // both fixed
                      "x(T)=0, y(T)=0.3, theta1(0)=1, theta2(0)=4"),    // legs start fixed
    [](const ::testing::TestParamInfo<std::string>& info) {
      return "Family" + std::to_string(info.index);
    });

TEST(GlobalSearchTest, SameSeedSameResultAndDistinctList) {
  const GlobalSearchResult a = Search("x(T)=0.4, y(T)=-0.2", false, 3);
  const GlobalSearchResult b = Search("x(T)=0.4, y(T)=-0.2", false, 3);
  // Open legs to this target have several extremals; with fewer the list checks below
  // would hold vacuously.
  ASSERT_GE(a.extremals.size(), 2u);
  ASSERT_EQ(a.extremals.size(), b.extremals.size());
  for (std::size_t i = 0; i < a.extremals.size(); ++i) {
    EXPECT_EQ(a.extremals[i].energy(), b.extremals[i].energy());
    EXPECT_EQ(a.extremals[i].nodes, b.extremals[i].nodes);
  }
  // Sorted, and no two entries are the same extremal modulo the symmetries.
  for (std::size_t i = 1; i < a.extremals.size(); ++i) {
    EXPECT_LE(a.extremals[i - 1].energy(), a.extremals[i].energy());
    for (std::size_t j = 0; j < i; ++j) EXPECT_FALSE(SameExtremal(a.extremals[i], a.extremals[j]));
  }
}

TEST(GlobalSearchTest, MirrorImagesAreTheSameExtremal) {
  // Leg exchange composed with a reflection maps an extremal of x(T)=0 to another one of the
  // same problem; the search must report it once.
  const GlobalSearchResult r = Search("x(T)=0, y(T)=0.5", false, 2);
  for (std::size_t i = 1; i < r.extremals.size(); ++i) {
    EXPECT_GT(r.extremals[i].energy() - r.extremals[i - 1].energy(),
              1e-6 * r.extremals[i].energy());
  }
}

TEST(GlobalSearchTest, TimeLimitStopsCleanly) {
  ShootingProblem problem{BoundaryConditions::Parse("x(T)=0.1, y(T)=0.5, phi(T)=phi(0), stroke")};
  GlobalSearchOptions options;
  options.max_seconds = 1e-9;
  const GlobalSearchResult r = FindExtremals(problem, options);
  EXPECT_TRUE(r.time_limited);
  options.starts = 0;
  EXPECT_THROW(FindExtremals(problem, options), std::invalid_argument);
}

}  // namespace
}  // namespace nauplius::shooting

namespace nauplius::shooting {
namespace {

TEST(GlobalSearchSymmetryTest, RotatedAndMirroredTargetsGiveTheSameEnergy) {
  // docs/methods.md §M6, "Equivalent problems": with φ(0) free, φ(T) = φ(0) and a stroke, a
  // rotation of the plane maps the problem for target d to the one for R d, so the optimal
  // energy depends on |d| only. Targets from a fixed random draw, each turned by random
  // angles (in floating point: the images differ in their last bits) and mirrored.
  std::mt19937 rng(20261217);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int trial = 0; trial < 2; ++trial) {
    const double r = 0.3 + 0.6 * unit(rng), a = 2 * kPi * unit(rng);
    std::vector<Eigen::Vector2d> images = {{r * std::cos(a), r * std::sin(a)}};
    images.push_back({-images[0].x(), images[0].y()});
    const double turn = 2 * kPi * unit(rng);
    images.push_back(Eigen::Rotation2Dd(turn).toRotationMatrix() * images[0]);
    std::vector<double> energies;
    for (const Eigen::Vector2d& d : images) {
      const GlobalSearchResult found = Search(
          fmt::format("x(T)={:.17g}, y(T)={:.17g}, phi(T)=phi(0), stroke", d.x(), d.y()), false);
      ASSERT_FALSE(found.extremals.empty()) << d.transpose();
      EXPECT_TRUE(found.extremals.front().converged());
      energies.push_back(found.extremals.front().energy());
    }
    for (double e : energies) EXPECT_NEAR(e, energies.front(), 1e-10 * energies.front()) << trial;
  }
}

TEST(GlobalSearchFarTargetTest, FourTimesTheElasticaDistanceConvergesWithDefaults) {
  // docs/methods.md §M6, "Far targets": |d| = 2.1 (the elastica's is 0.51), at an angle no
  // axis singles out. Converged with the default options, and its energy is the continuous
  // problem's: the interior-point transcription warm-started from its legs at N = 200 and
  // 400, extrapolated (measured remainder ~1e-5 relative; bound 2e-4).
  const double r = 2.1, a = 2.3;
  const std::string bc = fmt::format("x(T)={:.17g}, y(T)={:.17g}, phi(T)=phi(0), stroke",
                                     r * std::cos(a), r * std::sin(a));
  ShootingProblem problem{BoundaryConditions::Parse(bc)};
  // The progress the search reports on the way (docs/cli.md "shoot"): every best energy is of
  // this problem, never one of the scaled-down target's search (whose energies are ~16× lower).
  std::mutex mutex;
  std::vector<SearchProgress> reports;
  GlobalSearchOptions options;
  options.progress = [&](const SearchProgress& p) {
    std::lock_guard<std::mutex> lock(mutex);
    reports.push_back(p);
  };
  const GlobalSearchResult found = FindExtremals(problem, options);
  ASSERT_FALSE(found.extremals.empty()) << found.stop_message;
  const Extremal& best = found.extremals.front();
  ASSERT_TRUE(best.converged());
  EXPECT_NEAR(best.energy(),
              ExtrapolatedDirectEnergy(problem, best, 200, DirectMethod::kInteriorPoint),
              2e-4 * best.energy());
  std::set<std::string> stages;
  for (const SearchProgress& p : reports) {
    stages.insert(p.stage);
    if (p.best_energy != 0.0) EXPECT_GE(p.best_energy, best.energy() * (1 - 1e-9)) << p.stage;
    EXPECT_LE(p.done, p.total) << p.stage;
  }
  EXPECT_TRUE(stages.count("scaled target: direct")) << "the homotopy's search reported nothing";
  EXPECT_TRUE(stages.count("target homotopy"));
}

}  // namespace
}  // namespace nauplius::shooting
