#include "nauplius/core/heap_reuse.h"

#include <cstdlib>  // defines __GLIBC__ on glibc systems

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace nauplius::core {

bool KeepFreedMemoryForReuse() {
#if defined(__GLIBC__)
  constexpr int kMiB = 1 << 20;
  // 32 MiB is glibc's largest mmap threshold on 64-bit systems; setting any of these also
  // turns off its dynamic adjustment of the threshold.
  const bool mmap_set = mallopt(M_MMAP_THRESHOLD, 32 * kMiB) == 1;
  const bool trim_set = mallopt(M_TRIM_THRESHOLD, 256 * kMiB) == 1;
  const bool pad_set = mallopt(M_TOP_PAD, 64 * kMiB) == 1;
  return mmap_set && trim_set && pad_set;
#else
  return false;
#endif
}

}  // namespace nauplius::core
