"""Energy of the cheapest stroke that moves the body to (x, y) and back to its orientation
(`stroke, phi(T)=phi(0)`) over a grid of targets, as a heat map: `nauplius.atlas`, which solves
the grid by continuation between neighbours (docs/methods.md §M9; here one problem per
distance, since rotations of the plane map the targets of one distance onto each other).

    python3 examples/python/energy_map.py [N [FIGURE.png [HALF_WIDTH]]]
                                  (N x N targets over [-HALF_WIDTH, HALF_WIDTH]^2, default 20, 1)
"""
import sys
import time

import numpy as np

import nauplius

n = int(sys.argv[1]) if len(sys.argv) > 1 else 20
figure = sys.argv[2] if len(sys.argv) > 2 else "energy_map.png"
half = float(sys.argv[3]) if len(sys.argv) > 3 else 1.0
started = time.perf_counter()
atlas = nauplius.atlas("x(T)=X, y(T)=Y, phi(T)=phi(0), stroke",
                       grid={"X": (-half, half, n), "Y": (-half, half, n)})
seconds = time.perf_counter() - started
energy = atlas.energy
print(f"{n}x{n} targets in {seconds:.1f} s ({atlas.json['sites']} distinct problems, "
      f"{atlas.json['searches']} global searches); {int(atlas.converged.sum())} converged; "
      f"energy range {np.nanmin(energy):.6g} .. {np.nanmax(energy):.6g}")

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

fig, ax = plt.subplots(figsize=(6, 5))
mesh = ax.pcolormesh(atlas.xs, atlas.ys, energy, shading="nearest")
if n >= 3:
    ax.contour(atlas.xs, atlas.ys, energy, levels=10, colors="k", linewidths=0.6)
fig.colorbar(mesh, label="energy")
ax.set(xlabel="x(T)", ylabel="y(T)", title="stroke, phi(T)=phi(0)", aspect="equal")
fig.savefig(figure)
plt.close(fig)
print(f"figure written to {figure}")
sys.exit(0 if atlas.completed else 1)
