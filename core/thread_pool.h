// One pool of worker threads for the whole process, and ParallelFor on top of it: independent
// tasks whose results go to caller-owned slots, so outcomes never depend on scheduling
// (docs/methods.md, "Threads"). The caller's thread always works on its own loop, so nested
// loops (segments inside a search's starts) cannot deadlock: a loop whose helpers are all
// busy elsewhere simply runs on its caller.
#pragma once

#include <functional>

namespace nauplius::core {

// Largest thread count accepted anywhere (options are validated against it).
inline constexpr int kMaxThreads = 64;

// Runs task(i) for i = 0..count−1 on up to `threads` threads (the caller's included).
// No task starts once stop() returns true or a task has thrown; the first exception thrown
// by a task is rethrown in the caller after every started task has finished.
// Requires 1 ≤ threads ≤ kMaxThreads (aborts otherwise: callers validate user input).
void ParallelFor(int count, int threads, const std::function<void(int)>& task,
                 const std::function<bool()>& stop = {});

// How many contiguous chunks ParallelForChunks cuts `count` items into on `threads` threads:
// one per thread, never more than items (0 for no items).
int ChunkCount(int count, int threads);

// Runs task(chunk, begin, end) for the ChunkCount(count, threads) contiguous ranges
// [begin, end) that cover 0..count−1 in order (chunk c: c·count/chunks to (c+1)·count/chunks),
// one per thread, through ParallelFor: for work that keeps state per thread (integrators) or
// must run in order within a chunk. Results go to caller-owned slots, so they do not depend on
// the schedule; with a fixed thread count, not on the chunks either. Rules as ParallelFor's.
void ParallelForChunks(int count, int threads,
                       const std::function<void(int chunk, int begin, int end)>& task);

// Worker threads the pool has started so far (it grows on demand up to kMaxThreads − 1).
int PoolWorkers();

}  // namespace nauplius::core
