// The bracket mechanism: a bracket known in closed form, antisymmetry, the Jacobi identity, and
// F1..F10 against tests/data/reference/brackets.json (40-digit independent computation).
#include "nauplius/core/lie_brackets.h"

#include <gtest/gtest.h>

#include <functional>
#include <random>

#include "nauplius/core/swimmer_model.h"
#include "tests/core/test_reference.h"

namespace nauplius::core {
namespace {

// Coordinate test fields on R^5 (only the first two coordinates move): X = ∂x, Y = x² ∂y.
struct FieldX {
  int dim() const { return 5; }
  template <typename S>
  void operator()(const S*, S* out) const {
    out[0] = S(1.0);
    for (int i = 1; i < 5; ++i) out[i] = S(0.0);
  }
};
struct FieldY {
  int dim() const { return 5; }
  template <typename S>
  void operator()(const S* q, S* out) const {
    for (int i = 0; i < 5; ++i) out[i] = S(0.0);
    out[1] = q[0] * q[0];
  }
};

template <typename Field>
Eigen::VectorXd Evaluate(const Field& field, const Eigen::VectorXd& q) {
  Eigen::VectorXd out(q.size());
  field(q.data(), out.data());
  return out;
}

TEST(LieBracketTest, ConventionOnCoordinateFields) {
  // [∂x, x²∂y] = DY·X − DX·Y = 2x ∂y with the convention [X,Y] = DY X − DX Y.
  Eigen::VectorXd q(5);
  q << 0.7, -1.0, 0.2, 0.3, 0.4;
  const Eigen::VectorXd b = Evaluate(LieBracket<FieldX, FieldY>{}, q);
  EXPECT_NEAR(b[1], 1.4, 1e-15);
  EXPECT_NEAR(b.norm() - std::abs(b[1]), 0.0, 1e-15);
  // [[X,Y],Y] = [2x∂y, x²∂y] = 0 and [X,[X,Y]] = 2∂y.
  const Eigen::VectorXd c = Evaluate(LieBracket<FieldX, LieBracket<FieldX, FieldY>>{}, q);
  EXPECT_NEAR(c[1], 2.0, 1e-15);
}

TEST(LieBracketTest, AntisymmetryAndJacobiIdentityOfControlFieldBrackets) {
  const SwimmerModel model;
  using F = ControlFieldOf;
  using B2 = LieBracket<F, F>;
  const F f1{&model, 0}, f2{&model, 1};
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> angle(-3.0, 9.0);
  for (int trial = 0; trial < 50; ++trial) {
    Eigen::VectorXd q(5);
    q << 0.3, -0.2, angle(rng), angle(rng), angle(rng);
    const Eigen::VectorXd f12 = Evaluate(B2{f1, f2}, q), f21 = Evaluate(B2{f2, f1}, q);
    EXPECT_LE((f12 + f21).cwiseAbs().maxCoeff(), 1e-15);
    // Jacobi with X = F1, Y = F2, Z = [F1, F2] = F3:
    // [X,[Y,Z]] + [Y,[Z,X]] + [Z,[X,Y]] = 0.
    const B2 z{f1, f2};
    const Eigen::VectorXd a = Evaluate(LieBracket<F, LieBracket<F, B2>>{f1, {f2, z}}, q);
    const Eigen::VectorXd b = Evaluate(LieBracket<F, LieBracket<B2, F>>{f2, {z, f1}}, q);
    const Eigen::VectorXd c = Evaluate(LieBracket<B2, B2>{z, {f1, f2}}, q);
    EXPECT_LE((a + b + c).cwiseAbs().maxCoeff(), 1e-14);
    // Jacobi with X = F1, Y = F3, Z = F4 = [F1, F3] (depth-3 brackets).
    using B3 = LieBracket<F, B2>;
    const B3 f4{f1, z};
    const Eigen::VectorXd d = Evaluate(LieBracket<F, LieBracket<B2, B3>>{f1, {z, f4}}, q);
    const Eigen::VectorXd e = Evaluate(LieBracket<B2, LieBracket<B3, F>>{z, {f4, f1}}, q);
    const Eigen::VectorXd g = Evaluate(LieBracket<B3, LieBracket<F, B2>>{f4, {f1, z}}, q);
    EXPECT_LE((d + e + g).cwiseAbs().maxCoeff(), 1e-13);
  }
}

TEST(LieBracketTest, PaperFieldsMatchIndependentReference) {
  // tests/data/reference/brackets.json: 25-digit values; agreement ≤ 1e-12 relative to the
  // largest component of each field (rounding of nested AD in double is ~1e-15).
  const nlohmann::json ref = testing::LoadReference("brackets.json");
  ASSERT_EQ(ref["convention"].get<std::string>(), kBracketConvention);
  const SwimmerModel model;
  int checked = 0;
  for (const auto& state : ref["states"]) {
    const Eigen::VectorXd q = testing::ToVector(state["state"]);
    const Eigen::Matrix<double, 5, 10> fields = PaperFields(model, q);
    for (int k = 0; k < 10; ++k) {
      const Eigen::VectorXd expected = testing::ToVector(state["fields"][PaperFieldName(k)]);
      const double scale = std::max(expected.cwiseAbs().maxCoeff(), 1e-3);
      EXPECT_LE((fields.col(k) - expected).cwiseAbs().maxCoeff(), 1e-12 * scale)
          << PaperFieldName(k) << " at the " << state["set"] << " state";
      ++checked;
    }
  }
  EXPECT_EQ(checked, 30);
}

// For n = 1, 3, 4 legs, [F_a, F_b] and [F_a, [F_a, F_b]] from the nested-dual brackets against
// brackets built from central finite differences of the control fields alone (an
// independent route: only ControlFields is shared). For one leg every bracket vanishes — the
// check there is that the dual machinery does not invent one.
Eigen::VectorXd FiniteDifferenceBracket(const SwimmerModel& model, const std::vector<int>& word,
                                        const Eigen::VectorXd& q, double h) {
  // The field of a word at q: a single index is F_i; [a, rest] = D(rest)·F_a − DF_a·rest.
  std::function<Eigen::VectorXd(const std::vector<int>&, const Eigen::VectorXd&)> field =
      [&](const std::vector<int>& w, const Eigen::VectorXd& x) -> Eigen::VectorXd {
    if (w.size() == 1) return ControlFields(model, x).col(w[0]);
    const std::vector<int> rest(w.begin() + 1, w.end());
    const Eigen::VectorXd fa = field({w[0]}, x), fr = field(rest, x);
    auto derivative = [&](const std::vector<int>& v, const Eigen::VectorXd& dir) {
      return Eigen::VectorXd((field(v, x + h * dir) - field(v, x - h * dir)) / (2 * h));
    };
    return Eigen::VectorXd(derivative(rest, fa) - derivative({w[0]}, fr));
  };
  return field(word, q);
}

TEST(LieBracketTest, ManyLegBracketsMatchFiniteDifferences) {
  for (int legs : {1, 3, 4}) {
    const SwimmerModel model = DefaultModel(legs);
    const Eigen::VectorXd q = Eigen::VectorXd::LinSpaced(model.state_dim(), 0.1, 2.9);
    for (const std::vector<int>& word :
         {std::vector<int>{0, legs - 1}, std::vector<int>{legs - 1, 0, legs - 1}}) {
      const Eigen::VectorXd exact = EvaluateBracket(model, word, q);
      const Eigen::VectorXd fd =
          FiniteDifferenceBracket(model, word, q, word.size() == 2 ? 1e-5 : 1e-3);
      EXPECT_LT((exact - fd).cwiseAbs().maxCoeff(), word.size() == 2 ? 1e-8 : 1e-5)
          << legs << " legs, word length " << word.size();
      if (legs == 1) {
        EXPECT_EQ(exact.cwiseAbs().maxCoeff(), 0.0);
      } else if (word.size() == 2) {
        EXPECT_GT(exact.head(3).norm(), 1e-3);  // not trivially 0
      }
    }
  }
  EXPECT_THROW(EvaluateBracket(SwimmerModel{2}, {0, 2}, Eigen::VectorXd::Zero(5)),
               std::invalid_argument);
  EXPECT_THROW(EvaluateBracket(SwimmerModel{2}, {}, Eigen::VectorXd::Zero(5)),
               std::invalid_argument);
}

}  // namespace
}  // namespace nauplius::core
