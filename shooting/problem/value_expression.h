// Numeric values in boundary-condition text and CLI number lists (docs/cli.md, "values are numbers
// or simple expressions with pi, + - * / and parentheses").
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace nauplius::shooting {

// Evaluates an expression such as "2*pi/3" or "-(1.5e-1 + pi)". Grammar:
//   expr := term (('+'|'-') term)*;  term := unary (('*'|'/') unary)*;
//   unary := ('+'|'-') unary | number | 'pi' | '(' expr ')'.
// Throws std::invalid_argument naming the offending token for malformed text, a non-finite
// result (e.g. division by zero) or trailing characters.
double EvaluateExpression(std::string_view text);

// Splits a comma-separated list and evaluates each entry. `what` names the option in error
// messages; `expected` is the required count (or -1 for any count ≥ 1), `layout` describes
// the entries ("phi,theta1,theta2"). Throws std::invalid_argument.
std::vector<double> ParseNumberList(std::string_view text, std::string_view what, int expected,
                                    std::string_view layout);

}  // namespace nauplius::shooting
