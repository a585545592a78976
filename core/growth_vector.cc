#include "nauplius/core/growth_vector.h"

#include <Eigen/LU>
#include <Eigen/SVD>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "nauplius/core/errors.h"
#include "nauplius/core/lie_brackets.h"

namespace nauplius::core {

namespace {

// All right-normed words of the given length whose innermost pair is not [F_i, F_i] = 0.
std::vector<std::vector<int>> RightNormedWords(int legs, int length) {
  std::vector<std::vector<int>> words = {{}};
  for (int position = 0; position < length; ++position) {
    std::vector<std::vector<int>> longer;
    for (const auto& w : words) {
      for (int leg = 0; leg < legs; ++leg) {
        if (position == length - 1 && length > 1 && w.back() == leg) continue;
        auto extended = w;
        extended.push_back(leg);
        longer.push_back(std::move(extended));
      }
    }
    words = std::move(longer);
  }
  return words;
}

}  // namespace

int NumericalRank(const Eigen::VectorXd& singular_values, double rank_tolerance) {
  if (singular_values.size() == 0) return 0;
  int rank = 0;
  while (rank < singular_values.size() &&
         singular_values[rank] > rank_tolerance * singular_values[0]) {
    ++rank;
  }
  return rank;
}

GrowthVector SmallGrowthVector(const SwimmerModel& model,
                               const Eigen::Ref<const Eigen::VectorXd>& q, double rank_tolerance) {
  ValidateModel(model);
  if (q.size() != model.state_dim()) {
    throw core::InputError("state must have " + std::to_string(model.state_dim()) +
                           " components, got " + std::to_string(q.size()));
  }
  const int dim = model.state_dim();
  GrowthVector result;
  Eigen::MatrixXd span(dim, 0);
  for (int length = 1; length <= kMaxBracketLength; ++length) {
    const auto words = RightNormedWords(model.legs, length);
    Eigen::MatrixXd extended(dim, span.cols() + static_cast<Eigen::Index>(words.size()));
    extended.leftCols(span.cols()) = span;
    for (std::size_t k = 0; k < words.size(); ++k) {
      extended.col(span.cols() + static_cast<Eigen::Index>(k)) =
          EvaluateBracket(model, words[k], q);
    }
    span = std::move(extended);
    const Eigen::VectorXd sigma = Eigen::JacobiSVD<Eigen::MatrixXd>(span).singularValues();
    const double sigma_max = sigma.size() > 0 ? sigma[0] : 0.0;
    const int rank = NumericalRank(sigma, rank_tolerance);
    result.dims.push_back(rank);
    result.smallest_kept.push_back(rank > 0 ? sigma[rank - 1] / sigma_max : 0.0);
    result.largest_dropped.push_back(rank < sigma.size() ? sigma[rank] / sigma_max : 0.0);
    if (rank == dim) {
      result.full_rank = true;
      break;
    }
  }
  return result;
}

std::string SingularSetName(SingularSet set) {
  switch (set) {
    case SingularSet::kRegular:
      return "regular";
    case SingularSet::kS1:
      return "S1";
    case SingularSet::kS2:
      return "S2";
    case SingularSet::kOther:
      return "other";
  }
  return "other";
}

SingularSet ClassifyByGrowth(const GrowthVector& growth) {
  if (growth.dims == std::vector<int>{2, 3, 5}) return SingularSet::kRegular;
  if (growth.dims == std::vector<int>{2, 3, 4, 5}) return SingularSet::kS1;
  if (growth.dims == std::vector<int>{2, 2, 3, 4, 5}) return SingularSet::kS2;
  return SingularSet::kOther;
}

SingularSet ClassifyByAngle(double psi, double tolerance) {
  const double two_pi = 2.0 * std::numbers::pi;
  // Distance of psi to the nearest point of a + 2πZ.
  auto distance_to = [&](double a) {
    const double r = std::remainder(psi - a, two_pi);
    return std::abs(r);
  };
  if (distance_to(0.0) <= tolerance) return SingularSet::kS2;
  if (distance_to(kS1Angle) <= tolerance || distance_to(-kS1Angle) <= tolerance)
    return SingularSet::kS1;
  return SingularSet::kRegular;
}

double FrameDeterminant(const SwimmerModel& model, const Eigen::Ref<const Eigen::VectorXd>& q) {
  const Eigen::Matrix<double, 5, 10> fields = PaperFields(model, q);
  const Eigen::Matrix<double, 5, 5> frame = fields.leftCols<5>();
  return frame.determinant();
}

double PaperDeterminantFactor(double psi) {
  const double s = std::sin(psi / 2.0);
  return s * s * s * s * (25.0 * std::cos(2.0 * psi) + 120.0 * std::cos(psi) + 79.0);
}

}  // namespace nauplius::core
