"""matplotlib figures of an extremal and of a sweep, drawn from the same panel list as the
command line's gnuplot figures (the library's figure specification, docs/cli.md "Figures"):
the same panels, titles, axis labels, curves, colours and overlays. matplotlib is imported
only when a figure is drawn."""

import functools as _functools
import json as _json

import numpy as _np

from . import _nauplius


@_functools.lru_cache(maxsize=1)
def figure_spec():
    """The figure specification both front ends draw from: {"extremal": [panel, ...],
    "sweep": [panel, ...], "sweep_leg_paths", "style": {...}}; each panel a dict with name,
    title, x_label, y_label, y2_label, x_column, curves (column, label, color, right_axis,
    dashed), equal_scales, start_end_markers, leg_box, levels, boundary_arcs ("none",
    "either", "theta1", "theta2") and conjugate_times."""
    return _json.loads(_nauplius.figure_spec())


def _pyplot():
    import matplotlib
    if matplotlib.get_backend().lower() not in ("agg", "pdf", "svg", "ps", "cairo"):
        try:
            import matplotlib.pyplot as plt  # noqa: F401
        except Exception:  # no display: draw off-screen
            matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def boundary_samples(extremal, legs="either"):
    """A boolean array over extremal.t: True on the samples inside a boundary arc on which
    `legs` rests ("either", "theta1" or "theta2")."""
    t = _np.asarray(extremal.t, dtype=float)
    resting = _np.zeros(t.shape, dtype=bool)
    for arc in getattr(extremal, "arcs", None) or []:
        if arc.get("kind") != "boundary":
            continue
        if legs != "either" and not arc.get("face", "").startswith(legs + "="):
            continue
        resting |= (t >= arc["t0"]) & (t <= arc["t1"])
    return resting


def _columns(extremal):
    table = _np.asarray(extremal.trajectory, dtype=float)
    return {name: table[:, i] for i, name in enumerate(extremal.columns)}


def _leg_box(plt, ax, style, limits):
    ax.add_patch(plt.Rectangle((0, _np.pi), _np.pi, _np.pi, fill=False, lw=2,
                               color=style["box_color"], label=style["box_label"]))
    lo, hi = limits
    line = _np.linspace(lo - 10, hi + 10, 2)
    for k in range(-3, 4):
        for sign, color, dash, label in ((1, style["s1_color"], "--", style["s1_label"]),
                                         (-1, style["s1_color"], "--", None),
                                         (0, style["s2_color"], ":", style["s2_label"])):
            ax.plot(line, line + sign * style["s1_offset"] + 2 * _np.pi * k, color=color,
                    ls=dash, lw=1, label=label if k == -3 else None)


def _legend_below(ax, extra=()):
    handles, labels = [], []
    for a in (ax,) + tuple(extra):
        h, l = a.get_legend_handles_labels()
        handles += h
        labels += l
    if handles:
        ax.legend(handles, labels, loc="upper center", bbox_to_anchor=(0.5, -0.16), ncol=3,
                  fontsize="small", frameon=False)


def _draw_panel(plt, ax, panel, data, extremal, style, conjugate):
    """One panel of the specification over the trajectory columns `data`."""
    x = data[panel["x_column"]]
    right = ax.twinx() if panel["y2_label"] else None
    resting = (boundary_samples(extremal, panel["boundary_arcs"])
               if panel["boundary_arcs"] != "none" else None)
    if resting is not None and resting.any():  # no key entry for an arc that is not drawn
        label = style["boundary_arc_label"]
        for curve in panel["curves"]:
            if curve["right_axis"]:
                continue
            ax.plot(_np.where(resting, x, _np.nan), _np.where(resting, data[curve["column"]], _np.nan),
                    color=style["boundary_arc_color"], lw=style["boundary_arc_width"], label=label)
            label = None
    if panel["leg_box"]:
        _leg_box(plt, ax, style, (min(x.min(initial=0), _np.pi), max(x.max(initial=0), 2 * _np.pi)))
    for i, level in enumerate(panel["levels"]):
        ax.axhline(level, color=style["box_color"], ls="--", lw=1,
                   label=style["box_label"] if i == 0 else None)
    for curve in panel["curves"]:
        target = right if curve["right_axis"] else ax
        target.plot(x, data[curve["column"]], color=curve["color"], lw=1.5,
                    ls="--" if curve["dashed"] else "-", label=curve["label"])
    if panel["start_end_markers"] and panel["curves"] and len(x):
        y = data[panel["curves"][0]["column"]]
        ax.plot(x[:1], y[:1], "o", color="black", ms=7, label=style["start_label"], zorder=5)
        ax.plot(x[-1:], y[-1:], "s", color="black", ms=7, label=style["end_label"], zorder=5)
    if panel["conjugate_times"] and len(conjugate):
        for i, t in enumerate(conjugate):
            ax.axvline(t, color=style["conjugate_time_color"], ls=":", lw=1.5,
                       label=style["conjugate_time_label"] if i == 0 else None)
    ax.set(title=panel["title"], xlabel=panel["x_label"], ylabel=panel["y_label"])
    if panel["equal_scales"]:
        ax.set_aspect("equal", adjustable="datalim")
    if panel["leg_box"]:
        ax.set_xlim(min(x.min(initial=0), 0) - 0.3, max(x.max(initial=0), _np.pi) + 0.3)
        y = data[panel["curves"][0]["column"]]
        ax.set_ylim(min(y.min(initial=7), _np.pi) - 0.3, max(y.max(initial=0), 2 * _np.pi) + 0.3)
    if right is not None:
        right.set_ylabel(panel["y2_label"])
    ax.grid(True, ls=":", alpha=0.5)
    _legend_below(ax, (right,) if right is not None else ())


def _conjugate_times(extremal):
    verdict = getattr(extremal, "second_order", None) or {}
    T = extremal.T if extremal.T is not None else _np.inf
    return [t for t in verdict.get("conjugate_times") or [] if 0 < t <= T]


def plot(extremal, file=None, axes=None, ax=None, panel="path"):
    """The six panels of the command line's figure (`nauplius shoot --plot`): the body path
    with start and end, φ(t), the leg plane with the box, the singular lines S1/S2 and the
    boundary arcs, θ₁(t), θ₂(t), the controls and costates; conjugate times in (0, T] marked
    on the time panels. Returns the figure; with `file` (.png, .svg, .pdf, ...), saves it
    there too. `axes`: six matplotlib Axes to draw into (any shape that flattens to six, e.g.
    from plt.subplots(2, 3) or a subfigure's), in the order above; the figure they belong to
    gets the title and is the one returned (and saved). `ax`: one Axes to draw one panel
    into, `panel` naming it ("path", "orientation", "legs", "theta1", "theta2", "controls");
    the figure is left as it is (no title) and returned."""
    plt = _pyplot()
    spec = figure_spec()
    if ax is not None:
        return _plot_one_panel(plt, spec, extremal, file, axes, ax, panel)
    if axes is None:
        fig, axes = plt.subplots(2, 3, figsize=(15, 10), layout="constrained")
    axes = list(_np.asarray(axes, dtype=object).ravel())
    if len(axes) != len(spec["extremal"]) or not all(hasattr(ax, "plot") for ax in axes):
        raise ValueError(f"axes must be six matplotlib Axes, got {len(axes)} objects")
    fig = axes[0].figure
    data = _columns(extremal)
    conjugate = _conjugate_times(extremal)
    for ax, panel in zip(axes, spec["extremal"]):
        _draw_panel(plt, ax, panel, data, extremal, spec["style"], conjugate)
    state = "converged" if extremal.converged else "NOT converged"
    fig.suptitle(f"{extremal.bc}   E = {extremal.energy:.8g}   {state}")
    return _saved(plt, fig, file)


def _plot_one_panel(plt, spec, extremal, file, axes, ax, panel):
    if axes is not None:
        raise ValueError("give either axes (six Axes, the whole figure) or ax (one panel)")
    if not hasattr(ax, "plot") or not hasattr(ax, "figure"):
        raise ValueError(f"ax must be a matplotlib Axes, got {type(ax).__name__}")
    names = [p["name"] for p in spec["extremal"]]
    if panel not in names:
        raise ValueError(f"panel must be one of {', '.join(names)}, got {panel!r}")
    chosen = spec["extremal"][names.index(panel)]
    _draw_panel(plt, ax, chosen, _columns(extremal), extremal, spec["style"],
                _conjugate_times(extremal))
    return _saved(plt, ax.figure, file)


def _saved(plt, fig, file):
    # Written to a file, the figure is closed (still returned: it can be saved again), so that
    # plotting in a loop does not pile up open figures (matplotlib warns beyond 20).
    if file:
        fig.savefig(file)
        plt.close(fig)
    return fig


def _draw_energy(ax, panel, result, style):
    values = [p["value"] for p in result.points if p.get("converged")]
    energies = [p["energy"] for p in result.points if p.get("converged")]
    ax.plot(values, energies, "o-", ms=3, lw=1.5, color="#1f77b4", label="E")
    for points, marker, label in ((result.folds, "^", style["fold_label"]),
                                  (result.branch_points, "s", style["branch_point_label"])):
        if points:
            ax.plot([p["value"] for p in points], [p["energy"] for p in points], marker,
                    ls="none", ms=9, mfc="none", color="black", label=label)
    ax.set(title=panel["title"], xlabel=panel["x_label"].replace("{vary}", str(result.vary)),
           ylabel=panel["y_label"])


def _draw_sample_legs(plt, ax, panel, result, style):
    samples = getattr(result, "sample_legs", None) or []
    _leg_box(plt, ax, style, (0, 2 * _np.pi))
    low, high = [0.0, _np.pi], [_np.pi, 2 * _np.pi]
    colors = figure_spec()["sample_colors"]
    for i, sample in enumerate(samples):
        t1, t2 = _np.asarray(sample["theta1"]), _np.asarray(sample["theta2"])
        ax.plot(t1, t2, lw=1.5, color=colors[i % len(colors)],
                label=f"{result.vary} = {sample['value']:.4g}")
        low = [min(low[0], t1.min(initial=0)), min(low[1], t2.min(initial=7))]
        high = [max(high[0], t1.max(initial=0)), max(high[1], t2.max(initial=0))]
    ax.set(title=panel["title"], xlabel=panel["x_label"], ylabel=panel["y_label"],
           xlim=(low[0] - 0.3, high[0] + 0.3), ylim=(low[1] - 0.3, high[1] + 0.3))
    ax.set_aspect("equal", adjustable="box")


def plot_sweep(result, file=None, ax=None):
    """The command line's sweep figure (`nauplius sweep --plot`): the energy along the
    followed branch with folds (open triangles) and branch points (open squares), and the leg
    paths of up to five points spread along it, each labelled by its value (from the sweep's
    "sample_legs"). `ax`: one matplotlib Axes (the energy panel alone) or two (both panels)
    to draw into; their figure is returned, and saved with `file`."""
    plt = _pyplot()
    spec = figure_spec()
    energy_panel, legs_panel = spec["sweep"]
    if ax is None:
        _, ax = plt.subplots(1, 2, figsize=(14, 6.5), layout="constrained")
    axes = list(_np.asarray(ax, dtype=object).ravel())
    if len(axes) not in (1, 2) or not all(hasattr(a, "plot") for a in axes):
        raise ValueError(f"ax must be a matplotlib Axes or two of them, got {type(ax).__name__}")
    fig = axes[0].figure
    _draw_energy(axes[0], energy_panel, result, spec["style"])
    if len(axes) == 2:
        _draw_sample_legs(plt, axes[1], legs_panel, result, spec["style"])
    for a in axes:
        a.grid(True, ls=":", alpha=0.5)
        _legend_below(a)
    fig.suptitle(f"sweep of {result.vary} ({result.status})")
    return _saved(plt, fig, file)
