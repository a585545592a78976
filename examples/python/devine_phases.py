"""Oscillating legs θ_i(t) = a cos(t + k_i) + β_i over one period (docs/model.md §10): the net
rotation of two legs over their phase lag k₂, and the net rotation and displacement of three
legs over (k₂, k₃), the claims the paper attributes to Devine's three-leg study. Each stroke is
`nauplius.simulate` on a piecewise-linear path of PIECES pieces (the error of the net rotation
goes as PIECES⁻², printed from a second run at twice the pieces).

    python3 examples/python/devine_phases.py [N [FIGURE.png [PIECES]]]
                              (N x N phases over [0, 2π)², default 36; PIECES default 400)
"""
import math
import sys

import numpy as np

import nauplius

n = int(sys.argv[1]) if len(sys.argv) > 1 else 36
figure = sys.argv[2] if len(sys.argv) > 2 else "devine_phases.png"
pieces = int(sys.argv[3]) if len(sys.argv) > 3 else 400
A = 0.5  # amplitude (rad)
# Mean angles of two legs, one on each side of the body as in the leg box: opposite
# (β₂ = β₁ + π) and not.
BETA2 = {"beta = pi/2, 3pi/2": (math.pi / 2, 3 * math.pi / 2),
         "beta = pi/3, 5pi/3": (math.pi / 3, 5 * math.pi / 3)}
BETA3 = (math.pi / 4, math.pi / 2, 3 * math.pi / 4)  # and of three (all on one side)


def stroke(phases, betas, pieces=pieces):
    t = np.linspace(0.0, 2 * math.pi, pieces + 1)
    legs = A * np.cos(t[:, None] + np.asarray(phases)) + np.asarray(betas)
    r = nauplius.simulate(legs, t=t, samples=0)
    return r["net_rotation"], math.hypot(*r["net_displacement"])


lags = 2 * math.pi * np.arange(n) / n
two = {}
for label, betas in BETA2.items():
    two[label] = np.array([stroke((0.0, k), betas)[0] for k in lags])
    worst = int(np.argmax(np.abs(two[label])))
    check = stroke((0.0, lags[worst]), betas, 2 * pieces)[0]
    print(f"two legs (a = {A}, {label}): largest |net rotation| {abs(two[label][worst]):.6g} at "
          f"k2 = {lags[worst]:.4f} ({2 * pieces} pieces: {abs(check):.6g})")

rotation = np.zeros((n, n))
distance = np.zeros((n, n))
for i, k2 in enumerate(lags):
    for j, k3 in enumerate(lags):
        rotation[i, j], distance[i, j] = stroke((0.0, k2, k3), BETA3)
for name, field in (("|net rotation|", np.abs(rotation)), ("net displacement", distance)):
    i, j = np.unravel_index(int(np.argmax(field)), field.shape)
    print(f"three legs (a = {A}, beta = pi/4, pi/2, 3pi/4): largest {name} {field[i, j]:.6g} at "
          f"(k2, k3) = ({lags[i]:.4f}, {lags[j]:.4f}) = ({lags[i] / math.pi:.3f}pi, "
          f"{lags[j] / math.pi:.3f}pi); at (2pi/3, 4pi/3): "
          f"{abs(stroke((0, 2 * math.pi / 3, 4 * math.pi / 3), BETA3)[name == 'net displacement']):.6g}")

import matplotlib  # noqa: E402
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

fig, axes = plt.subplots(1, 3, figsize=(16, 4.8), layout="constrained")
for label, values in two.items():
    axes[0].plot(lags, values, "o-", ms=3, label=label)
axes[0].legend(loc="upper center", bbox_to_anchor=(0.5, -0.14), frameon=False, fontsize="small")
axes[0].set(title="two legs: net rotation over one period", xlabel="k₂ (k₁ = 0)",
            ylabel="φ(T) − φ(0) (rad)")
for ax, field, title in ((axes[1], rotation, "three legs: net rotation (rad)"),
                         (axes[2], distance, "three legs: net displacement")):
    c = ax.contourf(lags, lags, field.T, levels=20, cmap="viridis")
    ax.contour(lags, lags, field.T, levels=10, colors="white", linewidths=0.5)
    ax.plot([2 * math.pi / 3, 4 * math.pi / 3], [4 * math.pi / 3, 2 * math.pi / 3], "r+", ms=14,
            mew=2, label="(2π/3, 4π/3), (4π/3, 2π/3)")
    ax.set(title=title, xlabel="k₂", ylabel="k₃", aspect="equal")
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.14), frameon=False, fontsize="small")
    fig.colorbar(c, ax=ax)
for ax in axes:
    ax.grid(True, ls=":", alpha=0.5)
fig.savefig(figure)
print(f"figure: {figure}")
