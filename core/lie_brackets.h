// Lie brackets of vector fields by nested forward-mode AD, docs/model.md §4.
// Convention (stated everywhere it is printed): [X, Y](q) = DY(q)·X(q) − DX(q)·Y(q).
// DY·X is the derivative of Y along X: Y evaluated at q + εX(q) with ε a dual unit, so a
// bracket of depth k evaluates the control fields in k-fold nested duals. Every bracket
// F3..F10 of the paper is right-normed, [F_{w1}, [F_{w2}, … [F_{w(k−1)}, F_{wk}]]].
#pragma once

#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

#include "nauplius/core/dual.h"
#include "nauplius/core/swimmer_model.h"

namespace nauplius::core {

inline constexpr const char* kBracketConvention = "[X,Y]=DY X - DX Y";

// Longest right-normed bracket evaluated through the runtime interface.
inline constexpr int kMaxBracketLength = 6;

// [X, Y] for vector-field objects with `int dim() const` and
// `template <class S> void operator()(const S* q, S* out) const` (dim values each).
template <typename X, typename Y>
struct LieBracket {
  X x;
  Y y;
  int dim() const { return x.dim(); }

  template <typename S>
  void operator()(const S* q, S* out) const {
    using D = Dual<S, 1>;
    const int n = dim();
    std::array<S, kMaxStateDim> xq;
    std::array<D, kMaxStateDim> qd, yd, xd;
    x(q, xq.data());
    for (int i = 0; i < n; ++i) qd[i] = D(q[i], {xq[i]});
    y(qd.data(), yd.data());  // yd = Y(q) + ε DY·X
    for (int i = 0; i < n; ++i) qd[i] = D(q[i], {yd[i].v});
    x(qd.data(), xd.data());  // xd = X(q) + ε DX·Y
    for (int i = 0; i < n; ++i) out[i] = yd[i].d[0] - xd[i].d[0];
  }
};

// The right-normed bracket [F_{word[0]}, [F_{word[1]}, … F_{word[L−1]}]] of the control
// fields; word entries are leg indices 0..n−1 (0 = F1). Length 1 is the field itself.
template <int Length>
struct RightNormedBracket {
  const SwimmerModel* model;
  std::array<int, Length> word;
  int dim() const { return model->state_dim(); }

  template <typename S>
  void operator()(const S* q, S* out) const {
    if constexpr (Length == 1) {
      ControlField(*model, word[0], q, out);
    } else {
      RightNormedBracket<Length - 1> tail{model, {}};
      for (int k = 1; k < Length; ++k) tail.word[k - 1] = word[k];
      LieBracket<ControlFieldOf, RightNormedBracket<Length - 1>> bracket{
          ControlFieldOf{model, word[0]}, tail};
      bracket(q, out);
    }
  }
};

// Words (0-based leg indices) of the paper's fields F1..F10 (docs/model.md §4):
// F3 = [F1,F2], F4 = [F1,F3], F5 = [F2,F3], F6 = [F1,F4], F7 = [F1,F5], F8 = [F2,F4],
// F9 = [F2,F5], F10 = [F1,F6].
const std::vector<std::vector<int>>& PaperBracketWords();

// A right-normed bracket at q (double). word: 1..kMaxBracketLength leg indices; q: size 3+n.
// Throws std::invalid_argument for a bad word or state size.
Eigen::VectorXd EvaluateBracket(const SwimmerModel& model, const std::vector<int>& word,
                                const Eigen::Ref<const Eigen::VectorXd>& q);

// F1..F10 of the two-leg model at q (size 5) as the columns of a 5×10 matrix.
Eigen::Matrix<double, 5, 10> PaperFields(const SwimmerModel& model,
                                         const Eigen::Ref<const Eigen::VectorXd>& q);

// Name "F1".."F10" of column k (0-based) of PaperFields.
std::string PaperFieldName(int k);

}  // namespace nauplius::core
