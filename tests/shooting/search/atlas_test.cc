// The energy atlas (shooting/search/atlas.h) against independent values: cold global searches
// at single points, the unreduced grid against the rotation-reduced one, the mirror image of
// a family symmetric under y ↦ −y, and a resumed run against an uninterrupted one.
#include "nauplius/shooting/search/atlas.h"

#include <gtest/gtest.h>

#include <atomic>
#include <set>

#include "nauplius/shooting/io/shoot_run.h"

namespace nauplius::shooting {
namespace {

struct Grid {
  ShootingProblem problem;
  AtlasAxis x, y;
};

Grid TargetGrid(const std::string& rest, double x0, double x1, int nx, double y0, double y1,
                int ny) {
  Grid g{ShootingProblem{BoundaryConditions::Parse("x(T)=0.3, y(T)=0.2, " + rest)}, {}, {}};
  g.x = {"X", g.problem.bc.FindEquation("x(T)"), 0.0, 1.0, x0, x1, nx};
  g.y = {"Y", g.problem.bc.FindEquation("y(T)"), 0.0, 1.0, y0, y1, ny};
  return g;
}

AtlasOptions Options() {
  AtlasOptions o;
  ShootSettings settings;
  o.search.extremal = ShootExtremalOptions(settings, false);
  return o;
}

double ColdEnergy(const Grid& g, int i, int j) {
  ShootingProblem p = g.problem;
  p.bc.SetValue(g.x.equation, g.x.value(i));
  p.bc.SetValue(g.y.equation, g.y.value(j));
  GlobalSearchOptions search = Options().search;
  const GlobalSearchResult found = FindExtremals(p, search);
  EXPECT_FALSE(found.extremals.empty());
  return found.extremals.empty() ? 0.0 : found.extremals.front().energy();
}

TEST(AtlasAxisTest, SymmetricAxesHaveExactMirrorValues) {
  const AtlasAxis a{"X", 0, 0.0, 1.0, -1.0, 1.0, 41};
  for (int i = 0; i < 41; ++i) EXPECT_EQ(a.value(i), -a.value(40 - i)) << i;
  EXPECT_EQ(a.value(0), -1.0);
  EXPECT_EQ(a.value(40), 1.0);
  EXPECT_EQ(a.value(20), 0.0);
}

// Tiles on two threads (the atlas's parallel loop, which ThreadSanitizer runs in CI) give the
// map of one thread: the same energies, each point verified.
TEST(AtlasTest, TwoThreadsGiveTheMapOfOne) {
  const Grid g = TargetGrid("phi(0)=0, phi(T)=0.5", 0.1, 0.3, 2, 0.0, 0.1, 2);
  AtlasOptions one = Options(), two = Options();
  one.use_rotation = two.use_rotation = false;
  one.tile = two.tile = 1;
  one.threads = one.search.threads = 1;
  two.threads = two.search.threads = 2;
  const AtlasResult a = RunAtlas(g.problem, g.x, g.y, one);
  const AtlasResult b = RunAtlas(g.problem, g.x, g.y, two);
  ASSERT_EQ(a.status, AtlasStatus::kCompleted) << a.message;
  ASSERT_EQ(b.status, AtlasStatus::kCompleted) << b.message;
  ASSERT_EQ(a.points.size(), 4u);
  for (std::size_t k = 0; k < a.points.size(); ++k) {
    EXPECT_TRUE(b.points[k].extremal.converged()) << k;
    EXPECT_NEAR(a.points[k].extremal.energy(), b.points[k].extremal.energy(),
                1e-9 * a.points[k].extremal.energy())
        << k;
  }
}

// stroke, φ(T) = φ(0): one site per distance; every point agrees with the unreduced grid of
// one-point tiles (each point its own problem and its own cold search, then the rounds), and
// is verified on its own problem.
TEST(AtlasTest, RotationReducedMapEqualsTheUnreducedGridAndColdStarts) {
  const Grid g = TargetGrid("phi(T)=phi(0), stroke", -0.2, 0.2, 3, -0.2, 0.2, 3);
  AtlasOptions reduced = Options();
  const AtlasResult a = RunAtlas(g.problem, g.x, g.y, reduced);
  ASSERT_EQ(a.status, AtlasStatus::kCompleted) << a.message;
  EXPECT_TRUE(a.rotation_reduced);
  EXPECT_EQ(a.sites, 3);  // distances 0, 0.2, 0.2·√2
  AtlasOptions unreduced = Options();
  unreduced.use_rotation = false;
  unreduced.tile = 1;
  const AtlasResult b = RunAtlas(g.problem, g.x, g.y, unreduced);
  ASSERT_EQ(b.status, AtlasStatus::kCompleted) << b.message;
  EXPECT_FALSE(b.rotation_reduced);
  for (std::size_t k = 0; k < a.points.size(); ++k) {
    EXPECT_TRUE(a.points[k].extremal.converged());
    EXPECT_LT(a.points[k].extremal.verification.residual, 1e-9);
    EXPECT_NEAR(a.points[k].extremal.energy(), b.points[k].extremal.energy(),
                1e-8 * (1.0 + b.points[k].extremal.energy()))
        << k;
  }
}

// φ(0) = φ(T) = 0 fixes the heading (no rotation to reduce by), but y ↦ −y with the mirror of
// the legs maps the family onto itself: the map must come out mirror-symmetric.
TEST(AtlasTest, FixedHeadingMapIsMirrorSymmetricAndNotAboveColdStarts) {
  const Grid g = TargetGrid("phi(0)=0, phi(T)=0, stroke", 0.2, 0.4, 2, -0.2, 0.2, 3);
  AtlasOptions o = Options();
  o.tile = 2;
  const AtlasResult a = RunAtlas(g.problem, g.x, g.y, o);
  ASSERT_EQ(a.status, AtlasStatus::kCompleted) << a.message;
  EXPECT_FALSE(a.rotation_reduced);
  for (int i = 0; i < 2; ++i) {
    const double low = a.points[std::size_t(i)].extremal.energy();
    const double high = a.points[std::size_t(2 * 2 + i)].extremal.energy();
    EXPECT_NEAR(low, high, 1e-8 * high) << i;
  }
  EXPECT_LE(a.points[3].extremal.energy(), ColdEnergy(g, 1, 1) * (1.0 + 1e-8));
}

// With the box, the branch a neighbour's continuation brings can be box-active where the
// unconstrained optimum fits inside the box (small distances): the check lattice's searches
// must find the lower one. Every point at or below a cold box search at its own target.
TEST(AtlasTest, BoxMapIsNotAboveColdBoxSearches) {
  // Measured without the check lattice (check_spacing 0): 11.098 at the innermost distance,
  // where the cold box search gives 7.021.
  const Grid g = TargetGrid("phi(T)=phi(0), stroke", -0.4, 0.4, 4, -0.4, 0.4, 4);
  AtlasOptions o = Options();
  ShootSettings settings;
  o.search.extremal = ShootExtremalOptions(settings, true);
  const AtlasResult a = RunAtlas(g.problem, g.x, g.y, o);
  ASSERT_EQ(a.status, AtlasStatus::kCompleted) << a.message;
  EXPECT_TRUE(a.rotation_reduced);
  std::set<int> checked;
  for (const AtlasPoint& point : a.points) {
    if (!checked.insert(point.site).second) continue;
    ShootingProblem p = g.problem;
    p.bc.SetValue(g.x.equation, g.x.value(point.i));
    p.bc.SetValue(g.y.equation, g.y.value(point.j));
    GlobalSearchOptions search = o.search;
    const GlobalSearchResult cold = FindExtremals(p, search);
    ASSERT_FALSE(cold.extremals.empty());
    EXPECT_LE(point.extremal.energy(), cold.extremals.front().energy() * (1.0 + 1e-8))
        << point.i << "," << point.j;
    EXPECT_LE(point.extremal.verification.box_violation, 1e-9);
  }
  EXPECT_EQ(checked.size(), 3u);  // distances 0.4·√2/3, 0.4·√10/3, 0.4·√2
}

// A map that keeps no trajectories (their memory grows with the map) gives each one back,
// equal to the trajectory of a map that kept them.
TEST(AtlasTest, TrajectoriesDroppedAndBroughtBackEqualTheKeptOnes) {
  const Grid g = TargetGrid("phi(T)=phi(0), stroke", 0.1, 0.3, 2, 0.1, 0.1, 1);
  const AtlasResult kept = RunAtlas(g.problem, g.x, g.y, Options());
  AtlasOptions o = Options();
  o.keep_trajectories = false;
  const AtlasResult dropped = RunAtlas(g.problem, g.x, g.y, o);
  ASSERT_EQ(kept.status, AtlasStatus::kCompleted) << kept.message;
  ASSERT_EQ(dropped.status, AtlasStatus::kCompleted) << dropped.message;
  for (std::size_t k = 0; k < kept.points.size(); ++k) {
    EXPECT_TRUE(dropped.points[k].extremal.verification.states.empty());
    const Extremal back = AtlasPointTrajectory(g.problem, g.x, g.y, dropped.points[k],
                                               o.search.extremal.verification);
    const auto& want = kept.points[k].extremal.verification;
    ASSERT_EQ(back.verification.states.size(), want.states.size());
    ASSERT_FALSE(want.states.empty());
    EXPECT_EQ(back.verification.times, want.times);
    for (std::size_t i = 0; i < want.states.size(); ++i)
      EXPECT_EQ(back.verification.states[i], want.states[i]) << k << " " << i;
    EXPECT_EQ(back.energy(), want.energy);
  }
}

// Cancelled after its second tile, then resumed from the records: the same map, bit for bit.
TEST(AtlasTest, ResumedRunEqualsAnUninterruptedOne) {
  const Grid g = TargetGrid("phi(0)=0, phi(T)=0, stroke", 0.2, 0.4, 3, -0.2, 0.2, 3);
  AtlasOptions o = Options();
  o.tile = 2;
  o.threads = 1;
  std::vector<AtlasRecord> all;
  o.record = [&](const AtlasRecord& r) { all.push_back(r); };
  const AtlasResult whole = RunAtlas(g.problem, g.x, g.y, o);
  ASSERT_EQ(whole.status, AtlasStatus::kCompleted) << whole.message;
  ASSERT_GE(all.size(), 5u);  // 4 tiles and at least the last round

  std::atomic<bool> cancel = false;
  AtlasOptions cut = Options();
  cut.tile = 2;
  cut.threads = 1;
  cut.stop = core::StopToken::After(0.0, &cancel);
  cut.search.stop = cut.stop;
  std::vector<AtlasRecord> partial;
  cut.record = [&](const AtlasRecord& r) {
    partial.push_back(r);
    if (partial.size() == 2) cancel = true;
  };
  const AtlasResult stopped = RunAtlas(g.problem, g.x, g.y, cut);
  EXPECT_EQ(stopped.status, AtlasStatus::kStopped);
  ASSERT_EQ(partial.size(), 2u);

  AtlasOptions again = Options();
  again.tile = 2;
  again.resume = partial;
  const AtlasResult resumed = RunAtlas(g.problem, g.x, g.y, again);
  ASSERT_EQ(resumed.status, AtlasStatus::kCompleted) << resumed.message;
  EXPECT_EQ(resumed.tiles_resumed, 2);
  for (std::size_t k = 0; k < whole.points.size(); ++k) {
    EXPECT_EQ(resumed.points[k].extremal.energy(), whole.points[k].extremal.energy()) << k;
    EXPECT_EQ(resumed.points[k].extremal.nodes, whole.points[k].extremal.nodes) << k;
  }
}

}  // namespace
}  // namespace nauplius::shooting
