#include "nauplius/shooting/problem/boundary_conditions.h"

#include <fmt/format.h>

#include <cctype>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

#include "nauplius/core/errors.h"
#include "nauplius/shooting/problem/value_expression.h"

namespace nauplius::shooting {

namespace {

constexpr const char* kNames[kComponents] = {"x", "y", "phi", "theta1", "theta2"};

std::string Trim(std::string_view s) {
  std::size_t a = 0, b = s.size();
  while (a < b && std::isspace(static_cast<unsigned char>(s[a]))) ++a;
  while (b > a && std::isspace(static_cast<unsigned char>(s[b - 1]))) --b;
  return std::string(s.substr(a, b - a));
}

bool WordCharacter(char c) {
  return std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '_';
}

// The text without spaces. Spaces separate tokens only: inside a number or a name ("1 0",
// "the ta1") they would silently change the meaning, so they are an error.
std::string RemoveSpaces(std::string_view s, std::string_view item) {
  std::string out;
  bool space_after_word = false;
  for (char c : s) {
    if (std::isspace(static_cast<unsigned char>(c))) {
      space_after_word = space_after_word || (!out.empty() && WordCharacter(out.back()));
      continue;
    }
    if (space_after_word && WordCharacter(c) && !out.empty() && WordCharacter(out.back())) {
      throw core::InputError("a space inside a number or name in '" + std::string(item) + "'");
    }
    space_after_word = false;
    out += c;
  }
  return out;
}

int ComponentIndex(const std::string& name, const std::string& item) {
  for (int c = 0; c < kComponents; ++c) {
    if (name == kNames[c]) return c;
  }
  throw core::InputError("unknown component '" + name + "' in '" + item +
                         "' (components: x, y, phi, theta1, theta2)");
}

// Reads "name(0)" or "name(T)" at the start of s; returns the component and end flag and
// advances pos. Returns false if s does not start with such a reference.
bool ReadReference(const std::string& s, std::size_t& pos, const std::string& item, int& component,
                   bool& at_end) {
  std::size_t i = pos;
  while (i < s.size() && (std::isalnum(static_cast<unsigned char>(s[i])) || s[i] == '_')) ++i;
  if (i == pos || i >= s.size() || s[i] != '(') return false;
  const std::string name = s.substr(pos, i - pos);
  const std::size_t close = s.find(')', i);
  if (close == std::string::npos) throw core::InputError("missing ')' in '" + item + "'");
  const std::string when = s.substr(i + 1, close - i - 1);
  if (name == "pi") return false;
  component = ComponentIndex(name, item);
  if (when == "0") {
    at_end = false;
  } else if (when == "T") {
    at_end = true;
  } else {
    throw core::InputError("'" + name + "(" + when + ")' in '" + item +
                           "': a component is evaluated at 0 or T");
  }
  pos = close + 1;
  return true;
}

double Value(const std::string& text, const std::string& item) {
  double value = 0.0;
  try {
    value = EvaluateExpression(text);
  } catch (const std::invalid_argument& e) {
    throw core::InputError("in '" + item + "': " + e.what());
  }
  // Beyond this, energies (∝ distance² or angle²) and the work to reach them leave double
  // precision and any time budget; refused before computing (docs/guarantees.md, "Limits").
  if (std::abs(value) > kMaxBoundaryValue) {
    throw core::InputError(fmt::format("in '{}': the value {:g} is beyond the supported ±{:g}",
                                       item, value, kMaxBoundaryValue));
  }
  return value;
}

BoundaryEquation ParseEquation(const std::string& item) {
  const std::string s = RemoveSpaces(item, item);
  const std::size_t eq = s.find('=');
  if (eq == std::string::npos || s.find('=', eq + 1) != std::string::npos) {
    throw core::InputError("'" + item +
                           "' is not an equation 'c(0)=v', 'c(T)=v' or "
                           "'c(T)=c(0)+v'");
  }
  const std::string left = s.substr(0, eq), right = s.substr(eq + 1);
  std::size_t pos = 0;
  int component = 0;
  bool left_at_end = false;
  if (!ReadReference(left, pos, item, component, left_at_end) || pos != left.size()) {
    throw core::InputError("left side of '" + item + "' must be c(0) or c(T)");
  }
  if (right.empty()) throw core::InputError("missing value in '" + item + "'");
  BoundaryEquation equation;
  equation.component = component;
  equation.text = Trim(item);
  std::size_t rpos = 0;
  int other = 0;
  bool right_at_end = false;
  if (!ReadReference(right, rpos, item, other, right_at_end)) {
    equation.value = Value(right, item);
    (left_at_end ? equation.at_end : equation.at_start) = 1.0;
    return equation;
  }
  // A coupling c(T) = c(0) ± v (or c(0) = c(T) ± v).
  if (other != component) {
    throw core::InputError("'" + item +
                           "' couples two different components; only "
                           "c(T)=c(0)+v is supported");
  }
  if (right_at_end == left_at_end) {
    throw core::InputError("'" + item + "' relates a component to itself at the same end");
  }
  double offset = 0.0;
  if (rpos < right.size()) {
    if (right[rpos] != '+' && right[rpos] != '-') {
      throw core::InputError("in '" + item + "': expected '+' or '-' after " +
                             right.substr(0, rpos));
    }
    offset = Value(right.substr(rpos), item);  // the sign is part of the expression
  }
  // Normal form: c(T) − c(0) = v.
  const double sign = left_at_end ? 1.0 : -1.0;
  equation.at_end = 1.0;
  equation.at_start = -1.0;
  equation.value = sign * offset;
  return equation;
}

// Rank of the (a, b) rows of a component's equations and whether they are consistent.
struct ComponentSpan {
  int count = 0, rank = 0;
  Eigen::Vector2d basis;  // the row spanning a rank-1 span
};

ComponentSpan SpanOf(const std::vector<BoundaryEquation>& equations, int component) {
  ComponentSpan span;
  std::vector<Eigen::Vector2d> rows;
  for (const auto& e : equations) {
    if (e.component == component) rows.emplace_back(e.at_start, e.at_end);
  }
  span.count = static_cast<int>(rows.size());
  if (rows.empty()) return span;
  span.rank = 1;
  span.basis = rows[0];
  for (std::size_t i = 1; i < rows.size(); ++i) {
    const double det = rows[0][0] * rows[i][1] - rows[0][1] * rows[i][0];
    if (std::abs(det) > 1e-12) span.rank = 2;
  }
  return span;
}

bool IsMultipleOfTwoPi(double v) {
  const double k = v / (2.0 * std::numbers::pi);
  return std::abs(k - std::round(k)) < 1e-12;
}

}  // namespace

const char* ComponentName(int component) { return kNames[component]; }

std::string BoundaryEquation::lhs() const {
  // Normal forms: (1,0) → c(0); (0,1) and (−1,1) → c(T).
  return std::string(kNames[component]) + (at_end != 0.0 ? "(T)" : "(0)");
}

BoundaryConditions BoundaryConditions::Parse(std::string_view text) {
  // Real conditions are a few dozen characters; the bounds keep messages one readable line.
  constexpr std::size_t kMaxText = 4000, kMaxItem = 200;
  if (text.size() > kMaxText) {
    throw core::InputError("--bc is too long (" + std::to_string(text.size()) + " characters)");
  }
  if (Trim(text).empty()) {
    throw core::InputError("--bc: empty boundary conditions (give at least one equation)");
  }
  BoundaryConditions bc;
  std::string item;
  auto flush = [&](const std::string& raw) {
    const std::string trimmed = Trim(raw);
    if (trimmed.empty()) {
      throw core::InputError("empty item in --bc '" + std::string(text.substr(0, 80)) + "'");
    }
    if (trimmed.size() > kMaxItem) {
      throw core::InputError("--bc item too long (" + std::to_string(trimmed.size()) +
                             " characters): '" + trimmed.substr(0, 40) + "...'");
    }
    if (trimmed == "stroke") {
      for (int c = 3; c < 5; ++c) {
        BoundaryEquation e;
        e.component = c;
        e.at_start = -1.0;
        e.at_end = 1.0;
        e.text = std::string(kNames[c]) + "(T)=" + kNames[c] + "(0) (stroke)";
        bc.equations_.push_back(e);
      }
      return;
    }
    bc.equations_.push_back(ParseEquation(trimmed));
  };
  for (char c : text) {
    if (c == ',' || c == ';') {
      flush(item);
      item.clear();
    } else {
      item += c;
    }
  }
  flush(item);
  for (int c : {0, 1}) {
    bool given = false;
    for (const auto& e : bc.equations_)
      given |= e.component == c && e.at_start != 0.0 && e.at_end == 0.0;
    if (!given) {
      BoundaryEquation e;
      e.component = c;
      e.at_start = 1.0;
      e.text = std::string(kNames[c]) + "(0)=0 (implied)";
      e.implied = true;
      bc.equations_.push_back(e);
    }
  }
  bc.Validate();
  return bc;
}

void BoundaryConditions::Validate() const {
  for (int c = 0; c < kComponents; ++c) {
    std::vector<const BoundaryEquation*> mine;
    for (const auto& e : equations_) {
      if (e.component == c) mine.push_back(&e);
    }
    if (mine.size() > 2) {
      throw core::InputError(fmt::format(
          "too many equations for {} ({}): at most two, one per end or a coupling ('{}', '{}', "
          "'{}')",
          kNames[c], mine.size(), mine[0]->text, mine[1]->text, mine[2]->text));
    }
    if (mine.size() == 2 && SpanOf(equations_, c).rank < 2) {
      // Parallel rows: the same equation twice, or two incompatible ones.
      const double scale = mine[1]->at_start != 0.0 ? mine[1]->at_start / mine[0]->at_start
                                                    : mine[1]->at_end / mine[0]->at_end;
      const bool same = std::abs(mine[1]->value - scale * mine[0]->value) <= 1e-12;
      throw core::InputError(fmt::format("{} equations for {}: '{}' and '{}'",
                                         same ? "duplicate" : "contradictory", kNames[c],
                                         mine[0]->text, mine[1]->text));
    }
  }
}

BoundarySystem BoundaryConditions::System() const {
  BoundarySystem system;
  system.equation_row.assign(equations_.size(), -1);
  int row = 0;
  for (int c = 0; c < kComponents; ++c) {
    const ComponentSpan span = SpanOf(equations_, c);
    for (std::size_t j = 0; j < equations_.size(); ++j) {
      const BoundaryEquation& e = equations_[j];
      if (e.component != c) continue;
      system.equation_row[j] = row;
      system.start(row, c) = e.at_start;
      system.end(row, c) = e.at_end;
      system.rhs[row] = e.value;
      system.labels.push_back(e.text);
      system.transversality.push_back(false);
      ++row;
    }
    const int pc = 5 + c;
    const std::string p = std::string("p_") + kNames[c];
    if (span.rank == 0) {
      // Free at both ends: p_c(0) = 0 and p_c(T) = 0.
      system.start(row, pc) = 1.0;
      system.labels.push_back(p + "(0)=0");
      system.transversality.push_back(true);
      ++row;
      system.end(row, pc) = 1.0;
      system.labels.push_back(p + "(T)=0");
      system.transversality.push_back(true);
      ++row;
    } else if (span.rank == 1) {
      // (−p(0), p(T)) ∥ (a, b)  ⇔  b·p(0) + a·p(T) = 0.
      const double a = span.basis[0], b = span.basis[1];
      system.start(row, pc) = b;
      system.end(row, pc) = a;
      system.labels.push_back(a == 0.0   ? p + "(0)=0"
                              : b == 0.0 ? p + "(T)=0"
                                         : p + "(T)=" + p + "(0)");
      system.transversality.push_back(true);
      ++row;
    }
  }
  if (row != kPhaseDim) {
    // Validate() guarantees two equations per component.
    throw std::logic_error("boundary system has " + std::to_string(row) + " rows");
  }
  return system;
}

std::string BoundaryConditions::ToText() const {
  std::string text;
  for (const auto& e : equations_) {
    std::string item;
    const std::string name = kNames[e.component];
    if (e.at_start != 0.0 && e.at_end != 0.0) {
      item = name + "(T)=" + name + "(0)";
      if (e.value != 0.0) item += fmt::format("{:+.17g}", e.value);
    } else if (e.at_end != 0.0) {
      item = name + fmt::format("(T)={:.17g}", e.value);
    } else {
      item = name + fmt::format("(0)={:.17g}", e.value);
    }
    text += (text.empty() ? "" : ", ") + item;
  }
  return text;
}

bool BoundaryConditions::phi_shift_invariant() const {
  for (const auto& e : equations_) {
    if (e.component == 2 && e.at_start + e.at_end != 0.0) return false;
  }
  return true;
}

bool BoundaryConditions::theta_shift_invariant() const {
  for (const auto& e : equations_) {
    if (e.component >= 3 && e.at_start + e.at_end != 0.0) return false;
  }
  return true;
}

bool BoundaryConditions::plane_rotation_invariant() const {
  for (const auto& e : equations_) {
    if (e.component >= 2) continue;
    // Only c(0) = 0 and c(T) = 0 are kept by rotations about the origin.
    if ((e.at_start != 0.0 && e.at_end != 0.0) || e.value != 0.0) return false;
  }
  return fixed_at_end(0) == fixed_at_end(1);
}

double BoundaryConditions::time_shift_defect() const {
  constexpr double kNever = std::numeric_limits<double>::infinity();
  const bool xy_free_at_end = !fixed_at_end(0) && !fixed_at_end(1);
  auto to_turn = [](double v) {
    const double k = std::round(v / (2.0 * std::numbers::pi));
    return std::abs(v - 2.0 * std::numbers::pi * k);
  };
  double defect = 0.0;
  for (int c = 2; c < kComponents; ++c) {
    std::vector<const BoundaryEquation*> mine;
    for (const auto& e : equations_) {
      if (e.component == c) mine.push_back(&e);
    }
    const bool coupled =
        mine.size() == 1 && mine[0]->at_start == -mine[0]->at_end && mine[0]->at_start != 0.0;
    if (c >= 3) {
      // Legs: periodic strokes only.
      if (!coupled || !IsMultipleOfTwoPi(mine[0]->value)) return kNever;
      continue;
    }
    // φ: coupled (any offset when (x, y)(T) are free: the rotation per stroke depends on ψ
    // only), or fixed at both ends (a body-label shift restores φ(0) after the time shift).
    if (coupled) {
      if (!xy_free_at_end) defect = std::max(defect, to_turn(mine[0]->value));
      continue;
    }
    if (mine.size() == 2 && fixed_at_start(2) && fixed_at_end(2)) {
      double start = 0.0, end = 0.0;
      for (const auto* e : mine)
        (e->at_end != 0.0 ? end : start) = e->value / (e->at_end != 0.0 ? e->at_end : e->at_start);
      if (!xy_free_at_end) defect = std::max(defect, to_turn(end - start));
      continue;
    }
    return kNever;
  }
  return defect;
}

bool BoundaryConditions::has_time_shift_symmetry() const { return time_shift_defect() < 1e-12; }

std::optional<BoundaryConditions> BoundaryConditions::NearestTimeShiftSymmetric() const {
  if (!std::isfinite(time_shift_defect())) return std::nullopt;
  BoundaryConditions symmetric = *this;
  double start = 0.0;
  for (const auto& e : equations_) {
    if (e.component == 2 && e.at_start != 0.0 && e.at_end == 0.0) start = e.value / e.at_start;
  }
  const double turn = 2.0 * std::numbers::pi;
  for (auto& e : symmetric.equations_) {
    if (e.component != 2) continue;
    if (e.at_start != 0.0 && e.at_end != 0.0) {
      e.value = turn * std::round(e.value / turn);  // coupled: the offset
    } else if (e.at_end != 0.0) {
      e.value = start + turn * std::round((e.value / e.at_end - start) / turn);
      e.at_end = 1.0;
    }
  }
  return symmetric;
}

bool BoundaryConditions::fixed_at_start(int component) const {
  for (const auto& e : equations_) {
    if (e.component == component && e.at_start != 0.0 && e.at_end == 0.0) return true;
  }
  return false;
}

bool BoundaryConditions::fixed_at_end(int component) const {
  for (const auto& e : equations_) {
    if (e.component == component && e.at_end != 0.0 && e.at_start == 0.0) return true;
  }
  return false;
}

int BoundaryConditions::FindEquation(std::string_view lhs) const {
  const std::string wanted = RemoveSpaces(lhs, lhs);
  for (std::size_t i = 0; i < equations_.size(); ++i) {
    if (equations_[i].lhs() == wanted) return static_cast<int>(i);
  }
  throw core::InputError("no boundary equation with left side '" + std::string(lhs) + "'");
}

void BoundaryConditions::SetValue(int index, double value) {
  equations_.at(static_cast<std::size_t>(index)).value = value;
}

}  // namespace nauplius::shooting
