"""Energy of the cheapest stroke that moves the body to (x, y) and back to its orientation
(`stroke, phi(T)=phi(0)`) over a grid of targets, as a heat map.

    python3 examples/python/energy_map.py [N [FIGURE.png]]     (N x N targets, default 20)

Neighbouring targets have nearby extremals: each target is first solved locally from its
solved left (else lower) neighbour (milliseconds); a cold global search runs where that fails and on a
coarse set of anchor targets, and the lower of the two is kept, so continuation only ever
saves time and never keeps a higher extremal where the anchors found a lower one.
"""
import sys
import time

import numpy as np

import nauplius

n = int(sys.argv[1]) if len(sys.argv) > 1 else 20
figure = sys.argv[2] if len(sys.argv) > 2 else "energy_map.png"
xs = np.linspace(-0.5, 0.5, n)
ys = np.linspace(0.05, 0.6, n)
energy = np.full((n, n), np.nan)
cold = 0
started = time.perf_counter()
previous_row = [None] * n
for j, y in enumerate(ys):
    left = None
    for i, x in enumerate(xs):
        targets = {"x(T)": float(x), "y(T)": float(y), "phi(T)": "phi(0)"}
        best = None
        for neighbour in (left, previous_row[i]):
            if neighbour is None:
                continue
            local = nauplius.shoot("stroke", targets=targets, guess=neighbour)
            if local.converged:
                best = local
                break
        anchor = (i % 5 == 0 and j % 5 == 0)
        if best is None or anchor:
            cold += 1
            found = nauplius.shoot("stroke", targets=targets)
            if found.converged and (best is None or found.energy < best.energy - 1e-9):
                best = found
        if best is not None:
            energy[j, i] = best.energy
        left = best
        previous_row[i] = best
seconds = time.perf_counter() - started
print(f"{n}x{n} targets in {seconds:.1f} s ({cold} cold searches); "
      f"{np.isfinite(energy).sum()} converged; energy range "
      f"{np.nanmin(energy):.6g} .. {np.nanmax(energy):.6g}")

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

fig, ax = plt.subplots(figsize=(6, 5))
mesh = ax.pcolormesh(xs, ys, energy, shading="nearest")
fig.colorbar(mesh, label="energy")
ax.set(xlabel="x(T)", ylabel="y(T)", title="stroke, phi(T)=phi(0)")
fig.savefig(figure)
print(f"figure written to {figure}")
sys.exit(0 if np.isfinite(energy).all() else 1)
