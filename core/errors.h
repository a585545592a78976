// The three ways nauplius reports that something went wrong (docs/guarantees.md):
//   - bad user input (BC text, options, files, sizes): InputError, a std::invalid_argument
//     whose message names the offending token; front ends print it on one line, exit 2;
//   - numerical failure (integration, no convergence, deadline): never an exception in the
//     solvers, which return status values with a code and a message; NumericalError only where
//     a function has no status to return it in (front ends exit 1);
//   - a broken internal invariant: NAUPLIUS_DEMAND aborts with a message in every build.
#pragma once

#include <stdexcept>
#include <string>

namespace nauplius::core {

// Bad input: the message names the offending token or option.
class InputError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

// A computation that could not be carried out (not the user's fault).
class NumericalError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Reading or writing a file failed; the message carries the OS reason.
class IoError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

namespace internal {
[[noreturn]] void AbortOnBrokenInvariant(const char* condition, const char* file, int line,
                                         const std::string& message);
}  // namespace internal

}  // namespace nauplius::core

// Aborts with "file:line: invariant 'condition' broken: message" when condition is false, in
// every build type (unlike assert). For conditions the library itself guarantees, never for
// user input.
#define NAUPLIUS_DEMAND(condition, message)                                              \
  do {                                                                                   \
    if (!(condition)) {                                                                  \
      ::nauplius::core::internal::AbortOnBrokenInvariant(#condition, __FILE__, __LINE__, \
                                                         (message));                     \
    }                                                                                    \
  } while (false)
