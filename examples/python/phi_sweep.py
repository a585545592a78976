"""Energy of a net rotation by phi(T) while moving to (0.1, 0.5) with a periodic stroke,
as phi(T) sweeps [-pi/2, pi/2], with the energy curve.

    python3 examples/python/phi_sweep.py [STEPS [FIGURE.png]]
"""
import math
import sys

import nauplius

steps = int(sys.argv[1]) if len(sys.argv) > 1 else 20
figure = sys.argv[2] if len(sys.argv) > 2 else "phi_sweep.png"
result = nauplius.sweep("x(T)=0.1, y(T)=0.5, phi(0)=0, stroke, phi(T)=0", vary="phi(T)",
                        from_=-math.pi / 2, to=math.pi / 2, steps=steps)
for value, energy in zip(result.values, result.energies):
    print(f"phi(T) = {value:+.4f}   energy {energy:.10g}")
print(f"{result.status}: {len(result.jumps)} jumps, {len(result.folds)} folds")
nauplius.plot_sweep(result, figure)
print(f"figure written to {figure}")
sys.exit(0 if result.completed else 1)
