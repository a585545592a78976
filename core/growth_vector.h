// Small growth vector of the distribution D = span{F1..Fn} at a point, det[F1..F5], and the
// classification of two-leg states into the regular set and the singular sets S1, S2
// (docs/model.md §4).
//
// D^1 = D, D^{k+1} = D^k + [D, D^k]; D^k is spanned by the right-normed brackets of length
// ≤ k (every bracket of length k is a combination of right-normed ones), and its dimension is
// the numerical rank of those vectors: singular values above kRankTolerance·σ_max count.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "nauplius/core/swimmer_model.h"

namespace nauplius::core {

// Relative singular-value threshold for the ranks of the flag. The brackets are O(0.01–1) and
// exact to ~1e-15, so 1e-8 separates true zeros from small nonzero values with a wide margin;
// points within ~1e-8 (in ψ) of S1 or S2 are reported as singular.
inline constexpr double kRankTolerance = 1e-8;

// Number of singular values (in decreasing order, as Eigen returns them) above
// rank_tolerance·σ_max: the numerical rank used for the flag and for covector spaces.
int NumericalRank(const Eigen::VectorXd& singular_values, double rank_tolerance = kRankTolerance);

struct GrowthVector {
  std::vector<int> dims;  // dim D^1, dim D^2, … until full rank (or kMaxBracketLength)
  // For each level: the smallest singular value counted in the rank and the largest one not
  // counted, both relative to σ_max (0 when none), so a reader can see the rank margin.
  std::vector<double> smallest_kept;
  std::vector<double> largest_dropped;
  bool full_rank = false;
  int degree_of_nonholonomy() const { return static_cast<int>(dims.size()); }
};

// The flag D^1 ⊂ D^2 ⊂ … at q (size 3+n). Throws std::invalid_argument on a bad size.
GrowthVector SmallGrowthVector(const SwimmerModel& model,
                               const Eigen::Ref<const Eigen::VectorXd>& q,
                               double rank_tolerance = kRankTolerance);

enum class SingularSet { kRegular, kS1, kS2, kOther };
std::string SingularSetName(SingularSet set);  // "regular", "S1", "S2", "other"

// Two legs: regular ⇔ (2,3,5), S1 ⇔ (2,3,4,5), S2 ⇔ (2,2,3,4,5) (the paper's claims, which
// the tests check against ClassifyByAngle); anything else is kOther.
SingularSet ClassifyByGrowth(const GrowthVector& growth);

// The paper's description: S2 = {ψ = 2πk}, S1 = {ψ = 2πk ± kS1Angle}, ψ = θ1 − θ2, with an
// absolute angle tolerance (docs/model.md (4.4)).
inline constexpr double kS1Angle = 2.2142974355881810;  // 2 arctan 2 (a test checks the digits)
SingularSet ClassifyByAngle(double psi, double tolerance);

// det[F1 F2 F3 F4 F5] at q (two legs, size 5).
double FrameDeterminant(const SwimmerModel& model, const Eigen::Ref<const Eigen::VectorXd>& q);

// The paper's factor sin⁴(ψ/2)(25 cos 2ψ + 120 cos ψ + 79) of det[F1..F5].
double PaperDeterminantFactor(double psi);

}  // namespace nauplius::core
