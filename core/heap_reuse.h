// Process-wide allocator setting for the programs that run solves (the command-line tools, the
// benchmarks, the Python module): memory the solvers free stays in the heap for their next
// allocation instead of going back to the kernel.
//
// Why: the interior-point direct stage (Ipopt with MUMPS) and the dense SQP steps allocate and
// free blocks of 0.1–10 MiB every iteration. With glibc's defaults the large ones are fresh
// mmap()s and the freed top of the heap is trimmed, so every iteration pays page faults for
// memory it just returned. Measured (this 2-core machine, medians of 5, results bit-identical):
// the rotation with the box 1.94 → 1.75 s, row (a) 0.154 → 0.145 s. The cost is resident
// memory that is not returned before exit, at most the run's own peak.
#pragma once

namespace nauplius::core {

// Sets glibc's mmap threshold to 32 MiB, its trim threshold to 256 MiB and its top pad to
// 64 MiB (mallopt). Returns false when the C library refused a setting (or is not glibc);
// the program then runs as before, only slower.
bool KeepFreedMemoryForReuse();

}  // namespace nauplius::core
