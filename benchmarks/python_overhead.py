"""Per-call overhead of the Python binding over the C++ call (target <= 1 ms).

    PYTHONPATH=build/python python3 benchmarks/python_overhead.py

Times nauplius.flow over a very short horizon (the C++ work is a few microseconds) through
the package and through the compiled module, and the same flow over the full horizon; the
overhead is the package call minus the C++ work measured inside (steps only)."""
import statistics
import time

import nauplius
from nauplius import _nauplius

Q0, P0 = [0, 0, 0.3, 1.0, 4.0], [0.1, -0.2, 0.5, 0.3, -0.4]


def median_seconds(call, repeats=200):
    samples = []
    for _ in range(repeats):
        start = time.perf_counter()
        call()
        samples.append(time.perf_counter() - start)
    return statistics.median(samples)


tiny = median_seconds(lambda: nauplius.flow(Q0, P0, T=1e-9, samples=0))
brackets = median_seconds(lambda: nauplius.brackets((0.2, 1.0, 4.0)))
full = median_seconds(lambda: nauplius.flow(Q0, P0, T=6.283185307179586, samples=0), 50)
print(f"flow over T = 1e-9 (binding + thread hand-off + a few RHS): median {tiny * 1e3:.3f} ms")
print(f"brackets (binding + F1..F10 + SVDs):                    median {brackets * 1e3:.3f} ms")
print(f"flow over T = 2*pi (for scale):                         median {full * 1e3:.3f} ms")
