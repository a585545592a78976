#include "nauplius/shooting/problem/value_expression.h"

#include <cctype>
#include <cmath>
#include <cstdlib>
#include <numbers>
#include <stdexcept>
#include <string>

#include "nauplius/core/errors.h"

namespace nauplius::shooting {

namespace {

// Parentheses and signs nested deeper than this are refused (real values need a handful).
constexpr int kMaxNesting = 100;

class ExpressionParser {
 public:
  explicit ExpressionParser(std::string_view text) : text_(text) {}

  double Parse() {
    if (AtEnd()) Fail("empty value");
    const double value = Expr();
    SkipSpace();
    if (!AtEnd()) Fail("unexpected '" + std::string(text_.substr(pos_)) + "'");
    if (!std::isfinite(value)) Fail("value is not finite");
    return value;
  }

 private:
  [[noreturn]] void Fail(const std::string& why) const {
    // Long input is cut in the message (one readable line).
    const std::string shown =
        text_.size() > 60 ? std::string(text_.substr(0, 57)) + "..." : std::string(text_);
    throw core::InputError("bad value '" + shown + "': " + why);
  }
  void SkipSpace() {
    while (pos_ < text_.size() && std::isspace(static_cast<unsigned char>(text_[pos_]))) ++pos_;
  }
  bool AtEnd() {
    SkipSpace();
    return pos_ >= text_.size();
  }
  bool Accept(char c) {
    SkipSpace();
    if (pos_ < text_.size() && text_[pos_] == c) {
      ++pos_;
      return true;
    }
    return false;
  }
  double Expr() {
    double value = Term();
    for (;;) {
      if (Accept('+'))
        value += Term();
      else if (Accept('-'))
        value -= Term();
      else
        return value;
    }
  }
  double Term() {
    double value = Unary();
    for (;;) {
      if (Accept('*')) {
        value *= Unary();
      } else if (Accept('/')) {
        const double divisor = Unary();
        if (divisor == 0.0) Fail("division by zero");
        value /= divisor;
      } else {
        return value;
      }
    }
  }
  double Unary() {
    // Recursion depth is bounded: a hostile "((((…" must not overflow the stack.
    if (++depth_ > kMaxNesting) {
      Fail("nested too deeply (more than " + std::to_string(kMaxNesting) + " levels)");
    }
    const double value = UnaryBody();
    --depth_;
    return value;
  }
  double UnaryBody() {
    if (Accept('-')) return -Unary();
    if (Accept('+')) return Unary();
    if (Accept('(')) {
      const double value = Expr();
      if (!Accept(')')) Fail("missing ')'");
      return value;
    }
    SkipSpace();
    if (text_.substr(pos_, 2) == "pi") {
      const std::size_t after = pos_ + 2;
      if (after >= text_.size() || !std::isalnum(static_cast<unsigned char>(text_[after]))) {
        pos_ = after;
        return std::numbers::pi;
      }
    }
    return Number();
  }
  double Number() {
    const std::size_t start = pos_;
    auto digit = [&](std::size_t i) {
      return i < text_.size() && std::isdigit(static_cast<unsigned char>(text_[i]));
    };
    std::size_t i = pos_;
    bool digits = false;
    while (digit(i)) ++i, digits = true;
    if (i < text_.size() && text_[i] == '.') {
      ++i;
      while (digit(i)) ++i, digits = true;
    }
    if (!digits) {
      std::size_t end = start;
      while (end < text_.size() && !std::isspace(static_cast<unsigned char>(text_[end])) &&
             std::string_view("+-*/()").find(text_[end]) == std::string_view::npos) {
        ++end;
      }
      const std::string token(text_.substr(start, std::max<std::size_t>(end - start, 1)));
      Fail(start >= text_.size() ? "value expected at end" : "'" + token + "' is not a number");
    }
    if (i < text_.size() && (text_[i] == 'e' || text_[i] == 'E')) {
      std::size_t j = i + 1;
      if (j < text_.size() && (text_[j] == '+' || text_[j] == '-')) ++j;
      if (digit(j)) {
        while (digit(j)) ++j;
        i = j;
      }
    }
    const std::string literal(text_.substr(start, i - start));
    pos_ = i;
    return std::strtod(literal.c_str(), nullptr);
  }

  std::string_view text_;
  std::size_t pos_ = 0;
  int depth_ = 0;
};

}  // namespace

double EvaluateExpression(std::string_view text) { return ExpressionParser(text).Parse(); }

std::vector<double> ParseNumberList(std::string_view text, std::string_view what, int expected,
                                    std::string_view layout) {
  std::vector<double> values;
  std::size_t start = 0;
  for (;;) {
    const std::size_t comma = text.find(',', start);
    const std::string_view item = text.substr(
        start, comma == std::string_view::npos ? std::string_view::npos : comma - start);
    try {
      values.push_back(EvaluateExpression(item));
    } catch (const std::invalid_argument& e) {
      throw core::InputError(std::string(what) + ": " + e.what());
    }
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  if (expected >= 0 && static_cast<int>(values.size()) != expected) {
    throw core::InputError(std::string(what) + " expects " + std::to_string(expected) +
                           " comma-separated numbers (" + std::string(layout) + "), got " +
                           std::to_string(values.size()));
  }
  return values;
}

}  // namespace nauplius::shooting
