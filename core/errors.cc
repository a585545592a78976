#include "nauplius/core/errors.h"

#include <cstdio>
#include <cstdlib>

namespace nauplius::core::internal {

void AbortOnBrokenInvariant(const char* condition, const char* file, int line,
                            const std::string& message) {
  std::fprintf(stderr, "nauplius: internal error at %s:%d: invariant '%s' broken: %s\n", file, line,
               condition, message.c_str());
  std::abort();
}

}  // namespace nauplius::core::internal
