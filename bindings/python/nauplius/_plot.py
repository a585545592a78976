"""matplotlib figures: the six panels of the command line's gnuplot figure for an extremal,
and the energy curve of a sweep. matplotlib is imported only when a figure is drawn."""

import numpy as _np


def _pyplot():
    import matplotlib
    if matplotlib.get_backend().lower() not in ("agg", "pdf", "svg", "ps", "cairo"):
        try:
            import matplotlib.pyplot as plt  # noqa: F401
        except Exception:  # no display: draw off-screen
            matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def boundary_samples(extremal):
    """A boolean array over extremal.t: True on the samples inside a boundary arc."""
    t = _np.asarray(extremal.t, dtype=float)
    resting = _np.zeros(t.shape, dtype=bool)
    for arc in getattr(extremal, "arcs", None) or []:
        if arc.get("kind") == "boundary":
            resting |= (t >= arc["t0"]) & (t <= arc["t1"])
    return resting


def plot(extremal, file=None, axes=None):
    """Six panels: the body path (x, y), the legs (theta1, theta2), phi(t), the leg angles
    over time, the controls u(t) and the costates p(t). Returns the figure; with `file`,
    saves it there too. `axes`: six matplotlib Axes to draw into (any shape that flattens to
    six, e.g. from plt.subplots(2, 3) or a subfigure's), in the order above; the figure they
    belong to gets the title and is the one returned (and saved)."""
    plt = _pyplot()
    t, q, p, u = extremal.t, extremal.q, extremal.p, extremal.u
    if axes is None:
        fig, axes = plt.subplots(2, 3, figsize=(13, 7.5))
    axes = list(_np.asarray(axes, dtype=object).ravel())
    if len(axes) != 6 or not all(hasattr(ax, "plot") for ax in axes):
        raise ValueError(f"axes must be six matplotlib Axes, got {len(axes)} objects")
    fig = axes[0].figure
    a, b, c, d, e, f = axes
    a.plot(q[:, 0], q[:, 1])
    a.set(xlabel="x", ylabel="y", title="body path", aspect="equal")
    b.plot(q[:, 3], q[:, 4])
    b.add_patch(plt.Rectangle((0, _np.pi), _np.pi, _np.pi, fill=False, ls="--", color="grey"))
    c.plot(t, q[:, 2])
    c.set(xlabel="t", ylabel="phi", title="orientation")
    d.plot(t, q[:, 3], label="theta1")
    d.plot(t, q[:, 4], label="theta2")
    # Boundary arcs (a leg resting on a face of the box, docs/box.md) in red, as in the
    # command line's figure: the theta plane and the leg angles over time.
    resting = boundary_samples(extremal)
    if resting.any():
        b.plot(_np.where(resting, q[:, 3], _np.nan), _np.where(resting, q[:, 4], _np.nan),
               color="red", lw=2.5, label="boundary arcs")
        for leg in (3, 4):
            d.plot(t, _np.where(resting, q[:, leg], _np.nan), color="red", lw=2.5)
        b.legend(fontsize="small")
    b.set(xlabel="theta1", ylabel="theta2", title="legs (box dashed, boundary arcs red)")
    d.set(xlabel="t", title="leg angles (boundary arcs red)")
    d.legend()
    e.plot(t, u[:, 0], label="u1")
    e.plot(t, u[:, 1], label="u2")
    e.set(xlabel="t", title="controls")
    e.legend()
    for i, name in enumerate(("px", "py", "pphi", "ptheta1", "ptheta2")):
        f.plot(t, p[:, i], label=name)
    f.set(xlabel="t", title="costates")
    f.legend(fontsize="small")
    fig.suptitle(f"{extremal.bc}: E = {extremal.energy:.10g} ({extremal.status})")
    if not hasattr(fig, "get_layout_engine") or fig.get_layout_engine() is None:
        fig.tight_layout()
    return _saved(plt, fig, file)


def _saved(plt, fig, file):
    # Written to a file, the figure is closed (still returned: it can be saved again), so that
    # plotting in a loop does not pile up open figures (matplotlib warns beyond 20).
    if file:
        fig.savefig(file)
        plt.close(fig)
    return fig


def plot_sweep(result, file=None, ax=None):
    """Energy against the swept value over the grid (converged points); folds (triangles)
    and branch points (squares) marked where the sweep found them. `ax`: a matplotlib Axes to
    draw into (its figure is returned, and saved with `file`)."""
    plt = _pyplot()
    if ax is None:
        fig, ax = plt.subplots(figsize=(7, 4.5))
    elif not hasattr(ax, "plot"):
        raise ValueError(f"ax must be a matplotlib Axes, got {type(ax).__name__}")
    fig = ax.figure
    ax.plot(result.values, result.energies, "o-", ms=3)
    for points, marker, label in ((result.folds, "^", "folds"),
                                  (result.branch_points, "s", "branch points")):
        if points:
            ax.plot([p["value"] for p in points], [p["energy"] for p in points], marker,
                    ls="none", ms=8, mfc="none", color="black", label=label)
    if result.folds or result.branch_points:
        ax.legend(fontsize="small")
    ax.set(xlabel=result.vary, ylabel="energy", title=f"sweep of {result.vary} ({result.status})")
    fig.tight_layout()
    return _saved(plt, fig, file)
