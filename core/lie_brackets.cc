#include "nauplius/core/lie_brackets.h"

#include <stdexcept>

#include "nauplius/core/errors.h"

namespace nauplius::core {

const std::vector<std::vector<int>>& PaperBracketWords() {
  static const std::vector<std::vector<int>> words = {
      {0},          {1},          {0, 1},       {0, 0, 1},    {1, 0, 1},
      {0, 0, 0, 1}, {0, 1, 0, 1}, {1, 0, 0, 1}, {1, 1, 0, 1}, {0, 0, 0, 0, 1}};
  return words;
}

namespace {
template <int Length>
void EvaluateFixedLength(const SwimmerModel& model, const std::vector<int>& word, const double* q,
                         double* out) {
  RightNormedBracket<Length> bracket{&model, {}};
  for (int k = 0; k < Length; ++k) bracket.word[k] = word[k];
  bracket(q, out);
}
}  // namespace

Eigen::VectorXd EvaluateBracket(const SwimmerModel& model, const std::vector<int>& word,
                                const Eigen::Ref<const Eigen::VectorXd>& q) {
  ValidateModel(model);
  if (q.size() != model.state_dim()) {
    throw core::InputError("state must have " + std::to_string(model.state_dim()) +
                           " components, got " + std::to_string(q.size()));
  }
  if (word.empty() || static_cast<int>(word.size()) > kMaxBracketLength) {
    throw core::InputError("bracket length must be 1.." + std::to_string(kMaxBracketLength));
  }
  for (int leg : word) {
    if (leg < 0 || leg >= model.legs) {
      throw core::InputError("bracket word refers to leg " + std::to_string(leg + 1) + " of a " +
                             std::to_string(model.legs) + "-leg model");
    }
  }
  const Eigen::VectorXd qc = q;
  Eigen::VectorXd out(model.state_dim());
  switch (word.size()) {
    case 1:
      EvaluateFixedLength<1>(model, word, qc.data(), out.data());
      break;
    case 2:
      EvaluateFixedLength<2>(model, word, qc.data(), out.data());
      break;
    case 3:
      EvaluateFixedLength<3>(model, word, qc.data(), out.data());
      break;
    case 4:
      EvaluateFixedLength<4>(model, word, qc.data(), out.data());
      break;
    case 5:
      EvaluateFixedLength<5>(model, word, qc.data(), out.data());
      break;
    case 6:
      EvaluateFixedLength<6>(model, word, qc.data(), out.data());
      break;
  }
  return out;
}

Eigen::Matrix<double, 5, 10> PaperFields(const SwimmerModel& model,
                                         const Eigen::Ref<const Eigen::VectorXd>& q) {
  if (model.legs != 2) throw core::InputError("F1..F10 are defined for two legs");
  Eigen::Matrix<double, 5, 10> fields;
  const auto& words = PaperBracketWords();
  for (int k = 0; k < 10; ++k) fields.col(k) = EvaluateBracket(model, words[k], q);
  return fields;
}

// (append, not "F" + to_string: GCC 12 warns falsely on that form, bug 105329)
std::string PaperFieldName(int k) { return std::string("F").append(std::to_string(k + 1)); }

}  // namespace nauplius::core
