// core/heap_reuse.h: after the call, a block of a few MiB comes from the heap rather than
// from its own mmap (glibc reports mmapped bytes in mallinfo2().hblkhd), and freeing it does
// not give the memory back.
#include "nauplius/core/heap_reuse.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <cstring>

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace nauplius::core {
namespace {

#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
constexpr bool kSanitizerAllocator = true;  // the sanitizers replace malloc (mallopt is a no-op)
#elif defined(__has_feature)
constexpr bool kSanitizerAllocator =
    __has_feature(address_sanitizer) || __has_feature(thread_sanitizer);
#else
constexpr bool kSanitizerAllocator = false;
#endif

#if defined(__GLIBC__)
TEST(HeapReuseTest, LargeBlocksComeFromTheHeapAndStayThere) {
  if (kSanitizerAllocator) GTEST_SKIP() << "the sanitizer's allocator replaces glibc's";
  ASSERT_TRUE(KeepFreedMemoryForReuse());
  // Above glibc's mmap threshold, also after its dynamic raises (at most 32 MiB, reached only
  // by freeing mmapped blocks that large), but below the 32 MiB set here.
  constexpr std::size_t kBlock = 24u << 20;
  const std::size_t mapped_before = mallinfo2().hblkhd;
  void* block = std::malloc(kBlock);
  ASSERT_NE(block, nullptr);
  std::memset(block, 1, kBlock);
  EXPECT_EQ(mallinfo2().hblkhd, mapped_before);  // not an mmap of its own
  const std::size_t heap_with_block = mallinfo2().arena;
  std::free(block);
  EXPECT_EQ(mallinfo2().arena, heap_with_block);  // the heap was not trimmed
}
#endif

}  // namespace
}  // namespace nauplius::core
