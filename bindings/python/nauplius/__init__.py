"""nauplius: energy-optimal swimming strokes of a two-legged copepod nauplius.

The same solver as the `nauplius` command line, with the same defaults, the same
verification and the same JSON (docs/python.md, docs/json.md):

    >>> import nauplius
    >>> e = nauplius.shoot(case="elastica")
    >>> e.converged, round(e.energy, 4)
    (True, 45.1266)

Bad input raises ValueError with the command line's one-line message; a run that does not
meet its tolerances returns an object with converged == False and the unmet tolerances in
`unmet` (the command line's exit status 1). Ctrl-C interrupts a long run (KeyboardInterrupt).
"""

import collections.abc as _collections_abc
import json as _json
import math as _math
import numbers as _numbers

import numpy as _np

from . import _nauplius

__version__ = _nauplius.__version__
__license__ = "BSD-3-Clause"  # LICENSE at the repository's root
from . import abnormal  # noqa: F401  (nauplius.abnormal.verify)
from ._plot import figure_spec, plot, plot_sweep  # noqa: F401

__all__ = ["shoot", "load", "analyze", "sweep", "atlas", "flow", "simulate", "brackets", "abnormal", "plot",
           "plot_sweep", "figure_spec", "Extremal", "SweepResult", "AtlasResult", "bc_text"]

import os as _os
import sys as _sys

# The case files (examples/NAME.json) installed with the package.
_EXAMPLES = _os.path.join(_os.path.dirname(__file__), "examples")


def _value_text(value, name):
    # Python and NumPy numbers alike (np.int64, np.float32 are numbers.Real); not bool.
    if isinstance(value, str):
        return value
    if isinstance(value, (bool, _np.bool_)) or not isinstance(value, _numbers.Real):
        raise ValueError(f"{name}: expected a number or an expression, got {value!r}")
    if not _math.isfinite(float(value)):
        raise ValueError(f"{name}: {value!r} is not a finite number")
    return repr(float(value))


def _count(value, name, low, high):
    # An integer count (Python or NumPy), within [low, high].
    if isinstance(value, (bool, _np.bool_)) or not isinstance(value, _numbers.Integral):
        raise ValueError(f"{name}: expected a whole number, got {value!r}")
    if not low <= int(value) <= high:
        raise ValueError(f"{name} must be between {low} and {high}, got {int(value)}")
    return int(value)


def _whole(value, name):
    # A whole number (Python or NumPy) of any size; the core checks its range with the CLI's
    # message.
    if isinstance(value, (bool, _np.bool_)) or not isinstance(value, _numbers.Integral):
        raise TypeError(f"{name}: expected a whole number, got {value!r}")
    return int(value)


def _optional_whole(value, name):
    return None if value is None else _whole(value, name)


def _real(value, name):
    if isinstance(value, (bool, _np.bool_)) or not isinstance(value, _numbers.Real):
        raise TypeError(f"{name}: expected a number, got {value!r}")
    return float(value)


def _optional_flag(value, name):
    if value is None or isinstance(value, (bool, _np.bool_)):
        return None if value is None else bool(value)
    raise TypeError(f"{name}: expected True, False or None, got {value!r}")


def _optional_text(value, name):
    if value is None or isinstance(value, str):
        return value
    raise TypeError(f"{name}: expected a string, got {value!r}")


def _text(value, name):
    if isinstance(value, str):
        return value
    raise TypeError(f"{name}: expected a string, got {value!r}")


def _save_whole(text, path):
    # Written whole or not at all: a temporary file beside `path`, then renamed over it.
    path = _os.fspath(path)
    folder = _os.path.dirname(_os.path.abspath(path))
    temporary = _os.path.join(folder, f".{_os.path.basename(path)}.{_os.getpid()}.tmp")
    try:
        with open(temporary, "w", encoding="utf-8") as out:
            out.write(text)
            out.write("\n")
        _os.replace(temporary, path)
    except OSError as error:
        if _os.path.exists(temporary):
            _os.unlink(temporary)
        raise ValueError(f"cannot write '{path}': {error.strerror}") from None


def bc_text(bc=None, targets=None):
    """Boundary-condition text from `bc` and keyword data, e.g.
    bc_text("stroke", {"x(T)": 0.1, "y(T)": 0.5, "phi(T)": "phi(0)"})
    == "stroke, x(T)=0.1, y(T)=0.5, phi(T)=phi(0)"."""
    parts = [bc] if _optional_text(bc, "bc") else []
    if targets is not None and not isinstance(targets, _collections_abc.Mapping):
        raise ValueError(f"targets: expected a dict such as {{'x(T)': 0.1}}, got {targets!r}")
    for lhs, value in (targets or {}).items():
        if not isinstance(lhs, str):
            raise ValueError(f"targets: keys are left sides such as 'x(T)', got {lhs!r}")
        parts.append(f"{lhs}={_value_text(value, lhs)}")
    return ", ".join(parts) if parts else None


class Extremal:
    """A verified (or not) normal extremal, as `nauplius shoot` reports it.

    Attributes: converged, status, reason, energy, residual, H_drift, box_violation,
    q0, qT, p0 (NumPy arrays of 5), T, bc, arcs, multipliers, unmet (list of messages),
    t (n,), q (n, 5), p (n, 5), u (n, 2) on the verification's dense samples,
    nodes ((K+1, 11): t and z at the shooting nodes), extremals (every distinct converged
    extremal, lowest first, as dicts, each with its "second_order"), second_order (the
    verdict of docs/methods.md §M8 as a dict: test, verdict "local_min" | "not_min" |
    "degenerate" | "not_analyzed", first_conjugate_time, margin, ...; None when not
    computed), json (the full document)."""

    def __init__(self, document, trajectory, columns):
        self.json = document
        self.status = document.get("status")
        self.reason = document.get("reason")
        self.converged = bool(document.get("converged", False))
        self.energy = document.get("energy", _math.nan)
        self.residual = document.get("residual", _math.nan)
        self.H_drift = document.get("H_drift", _math.nan)
        self.box_violation = document.get("box_violation", _math.nan)
        self.T = document.get("T")
        self.bc = document.get("bc")
        self.q0 = _np.array(document.get("q0", []), dtype=float)
        self.qT = _np.array(document.get("qT", []), dtype=float)
        self.p0 = _np.array(document.get("p0", []), dtype=float)
        self.arcs = document.get("arcs", [])
        self.multipliers = document.get("multipliers", {})
        self.extremals = document.get("extremals", [])
        self.second_order = document.get("second_order")
        self.unmet = document.get("verification", {}).get("unmet", [])
        self.nodes = _np.array(document.get("nodes", []), dtype=float).reshape(-1, 11)
        self.columns = list(columns)
        table = _np.asarray(trajectory, dtype=float).reshape(-1, max(len(columns), 1))
        self.trajectory = table
        self.t = table[:, 0] if len(columns) else _np.empty(0)
        self.q = table[:, 1:6] if len(columns) else _np.empty((0, 5))
        self.p = table[:, 6:11] if len(columns) else _np.empty((0, 5))
        self.u = table[:, 11:13] if len(columns) else _np.empty((0, 2))

    def to_json(self, indent=2):
        """The JSON text `nauplius shoot --json` writes for the same run."""
        return _json.dumps(self.json, indent=indent)

    def save(self, path):
        """Writes the JSON of to_json() to `path` (whole or not at all); nauplius.load and
        `nauplius analyze` read it back."""
        _save_whole(self.to_json(), path)

    def __repr__(self):
        return (f"Extremal(status={self.status!r}, energy={self.energy!r}, "
                f"residual={self.residual!r}, bc={self.bc!r})")


class SweepResult:
    """A sweep as `nauplius sweep` reports it: `grid` (one dict per requested value),
    `points` (in the order followed), `values` and `energies` (NumPy arrays over the grid,
    NaN where no converged point), `folds`, `branch_points`, `jumps`, `structure_events`
    (with the box), `verdict_events` (second-order verdict changes along the branch, located
    there), `sample_legs` (the leg paths of the figure), `status`, `json`; each grid point and
    each point has "second_order"."""

    def __init__(self, document):
        self.json = document
        self.status = document.get("status")
        self.reason = document.get("reason")
        self.completed = bool(document.get("completed", False))
        self.vary = document.get("vary")
        self.points = document.get("points", [])
        self.grid = document.get("grid", [])
        self.folds = document.get("folds", [])
        self.branch_points = document.get("branch_points", [])
        self.jumps = document.get("jumps", [])
        # With box=True: where the arc structure changes between grid points (docs/box.md).
        self.structure_events = document.get("structure_events", [])
        # Where the second-order verdict changes along the branch path, located by bisection
        # along the branch (docs/methods.md §M7, "Verdict events").
        self.verdict_events = document.get("verdict_events", [])
        # The leg paths plot_sweep draws: [{"value", "energy", "theta1", "theta2"}, ...].
        self.sample_legs = document.get("sample_legs", [])
        self.values = _np.array([g["value"] for g in self.grid], dtype=float)
        self.energies = _np.array([g["energy"] if g.get("converged") else _math.nan
                                   for g in self.grid], dtype=float)

    def to_json(self, indent=2):
        return _json.dumps(self.json, indent=indent)

    def save(self, path):
        """Writes the JSON of to_json() to `path` (whole or not at all)."""
        _save_whole(self.to_json(), path)

    def __repr__(self):
        return f"SweepResult(vary={self.vary!r}, status={self.status!r}, points={len(self.grid)})"


def _guess_text(guess):
    if guess is None:
        return None
    if isinstance(guess, Extremal):
        return _json.dumps(guess.json)
    if isinstance(guess, dict):
        return _json.dumps(guess)
    if isinstance(guess, (str, _os.PathLike)):  # a file: earlier JSON or a CSV trajectory
        # Read by the CLI's reader: regular files of bounded size only (ValueError otherwise).
        data = _nauplius.read_input_file(_os.fspath(guess), "guess file")
        return data.decode("utf-8", errors="replace")
    raise ValueError("guess: expected an Extremal, a shoot JSON dict or a file name")


def shoot(bc=None, *, case=None, targets=None, T=None, box=None, nodes=None, guess=None,
          starts=_nauplius.default_starts, seed=1, threads=2,
          shoot_best=_nauplius.default_shoot_best,
          energy_window=_nauplius.default_energy_window, random_starts=-1, max_seconds=0.0,
          max_iterations=100, rtol=_nauplius.default_shoot_rtol,
          atol=_nauplius.default_shoot_atol, method="adams",
          max_steps=_nauplius.default_max_steps, examples=_EXAMPLES, second_order=True,
          require_local_min=False, conjugate_horizon=0.0, progress=None):
    """Verified normal extremals, as `nauplius shoot`: the global search, or a local solve
    from `guess` (an Extremal, a shoot JSON dict, or a guess file). Returns an Extremal.
    second_order: the verdicts of docs/methods.md §M8 on every extremal; require_local_min:
    the best is the lowest certified local minimum (status "no_local_min" if none);
    conjugate_horizon: list conjugate times up to this time (default T).
    progress: the global search's progress, on Python's own thread at most every 20 ms — a
    callable given a dict {"stage", "done", "total", "converged", "best_energy" (None before
    the first), "elapsed", "stage_eta" (seconds left if the stage runs to its total: an upper
    bound, the stop rule usually ends sooner)}; True draws a bar on stderr (tqdm when it is
    installed). An exception raised by the callback stops the run and propagates."""
    text = bc_text(bc, targets)
    horizon = None if T is None else _value_text(T, "T")
    with _progress_reporter(progress) as report:
        document, trajectory, columns = _nauplius.shoot(
            text, _optional_text(case, "case"), horizon, _optional_flag(box, "box"),
            _optional_whole(nodes, "nodes"), _guess_text(guess), _whole(starts, "starts"),
            _whole(seed, "seed"), _whole(threads, "threads"), _whole(shoot_best, "shoot_best"),
            _real(energy_window, "energy_window"), _whole(random_starts, "random_starts"),
            _real(max_seconds, "max_seconds"), _whole(max_iterations, "max_iterations"),
            _real(rtol, "rtol"), _real(atol, "atol"), _text(method, "method"),
            _whole(max_steps, "max_steps"), _text(examples, "examples"),
            bool(second_order), bool(require_local_min),
            _real(conjugate_horizon, "conjugate_horizon"), report)
    return Extremal(_json.loads(document), trajectory, columns)


class _progress_reporter:
    """progress=None | True | callable → what the compiled core calls (None, a bar, the
    callable); the bar is closed when the run ends, however it ends."""

    def __init__(self, progress):
        if not (progress is None or progress is True or callable(progress)):
            raise TypeError("progress must be None, True or a callable taking a dict")
        self._bar = _ProgressBar() if progress is True else None
        self._report = self._bar if self._bar is not None else progress

    def __enter__(self):
        return self._report

    def __exit__(self, *exc):
        if self._bar is not None:
            self._bar.close()
        return False


class _ProgressBar:
    """progress=True: tqdm's bar when tqdm is installed, else one line redrawn on stderr."""

    def __init__(self):
        try:
            import tqdm  # noqa: F401 (optional)
            self._tqdm = tqdm.tqdm(total=0, unit="solve", leave=True)
        except ImportError:
            self._tqdm = None
        self._drawn = False

    def __call__(self, p):
        search = "converged" in p  # a search's report; else a sweep's or an atlas's
        if search:
            best = "-" if p["best_energy"] is None else f"{p['best_energy']:.8g}"
            detail = f"converged {p['converged']}   best E {best}"
            eta = p["stage_eta"]
            run = "global search"
        elif "value" in p:
            detail = (f"at {p['value']:.6g} (from {p['from']:.6g} to {p['to']:.6g})   "
                      f"E {p['energy']:.8g}")
            eta = None
            run = "sweep"
        else:
            detail = f"sites {p['solved_sites']}/{p['sites']}"
            eta = p["eta"]
            run = "atlas"
        if self._tqdm is not None:
            self._tqdm.set_description(f"{run}: {p['stage']}")
            self._tqdm.total = p["total"]
            self._tqdm.n = p["done"]
            self._tqdm.set_postfix_str(detail)
            return
        at_most = run != "atlas"  # the stop rule or the sweep's end usually comes sooner
        count = f"{p['done']} (of at most {p['total']})" if at_most else f"{p['done']}/{p['total']}"
        more = "" if eta is None else f" ({'stage ' if search else ''}<= {eta:.0f} s more)"
        _sys.stderr.write(f"\r  {run}: {p['stage']:<10} "
                          f"{count}   {detail}   {p['elapsed']:.1f} s{more}   ")
        _sys.stderr.flush()
        self._drawn = True

    def close(self):
        if self._tqdm is not None:
            self._tqdm.close()
        elif self._drawn:
            _sys.stderr.write("\n")


def load(path, *, max_seconds=60.0):
    """A saved result back: the JSON of `nauplius shoot --json` (or Extremal.to_json()) as an
    Extremal, that of `nauplius sweep --json` as a SweepResult. Everything is the saved
    document (load(f).to_json() is the file's JSON); an Extremal's dense trajectory (t, q, p,
    u), which the JSON does not hold, is integrated again from the saved nodes as they are (no
    solve) on the saved problem, and must verify with the saved energy to 1e-8 (ValueError if
    not). A result that did not converge comes back without a trajectory (empty t, q, p, u)."""
    text = _nauplius.read_input_file(_os.fspath(path), "result file").decode(
        "utf-8", errors="replace")
    try:
        document = _json.loads(text)
    except ValueError as error:
        raise ValueError(f"{_os.fspath(path)}: not a JSON result ({error})") from None
    if not isinstance(document, dict):
        raise ValueError(f"{_os.fspath(path)}: not a JSON result (expected an object)")
    if "grid" in document and "vary" in document:
        return SweepResult(document)
    if "bc" not in document or "nodes" not in document:
        raise ValueError(f"{_os.fspath(path)}: neither a shoot nor a sweep result "
                         "(no 'bc' and 'nodes', no 'grid' and 'vary')")
    if not document.get("converged") or not document.get("nodes"):
        return Extremal(document, [], [])
    converged, energy, trajectory, columns = _nauplius.reverify(text, float(max_seconds))
    saved = float(document.get("energy", _math.nan))
    if not converged or not abs(energy - saved) <= 1e-8 * max(1.0, abs(saved)):
        raise ValueError(f"{_os.fspath(path)}: the saved extremal does not re-verify "
                         f"(energy {saved!r} saved, {energy!r} again"
                         f"{'' if converged else ', not converged'})")
    return Extremal(document, trajectory, columns)


def analyze(extremal, *, conjugate_horizon=0.0, max_seconds=0.0):
    """The second-order verdict and the Euler-elastica fit of an extremal, as
    `nauplius analyze`: `extremal` is an Extremal, a shoot JSON dict or a shoot JSON file.
    Returns a dict {"converged", "energy", "second_order", "elastica_fit", ...}."""
    if isinstance(extremal, (str, _os.PathLike)):
        text = _nauplius.read_input_file(_os.fspath(extremal), "shoot JSON").decode(
            "utf-8", errors="replace")
    else:
        text = _guess_text(extremal)
    return _json.loads(_nauplius.analyze(text, float(conjugate_horizon), float(max_seconds)))


def sweep(bc=None, *, vary, from_, to, case=None, targets=None, steps=20, T=None, box=None,
          nodes=None, probe_every=1, continuation="arclength", max_points=0, second_order=True,
          seed=1, threads=2, max_seconds=0.0, rtol=_nauplius.default_shoot_rtol,
          atol=_nauplius.default_shoot_atol, start=None, examples=_EXAMPLES, progress=None):
    """Continuation in the constant of the equation whose left side is `vary`, as
    `nauplius sweep`. `start`: an Extremal (or shoot JSON dict) at `from_`. second_order:
    the verdict of docs/methods.md §M8 at every grid point (False: as --no-second-order).
    progress: as in shoot(), with dicts {"stage": "points", "done" (points so far), "total"
    (the point limit), "value" (of `vary` at the latest point), "energy", "from", "to",
    "elapsed"}."""
    text = bc_text(bc, targets)
    horizon = None if T is None else _value_text(T, "T")
    with _progress_reporter(progress) as report:
        document = _nauplius.sweep(
            text, _optional_text(case, "case"), horizon, _optional_flag(box, "box"),
            _optional_whole(nodes, "nodes"), _text(vary, "vary"),
            _value_text(from_, "from_"), _value_text(to, "to"), _whole(steps, "steps"),
            _whole(probe_every, "probe_every"), _text(continuation, "continuation"),
            _whole(max_points, "max_points"), bool(second_order), _whole(seed, "seed"),
            _whole(threads, "threads"), _real(max_seconds, "max_seconds"), _real(rtol, "rtol"),
            _real(atol, "atol"), _guess_text(start), _text(examples, "examples"),
            report)
    return SweepResult(_json.loads(document))


class AtlasResult:
    """An atlas as `nauplius atlas` reports it: the axis values `xs`, `ys`, and NumPy arrays of
    shape (len(ys), len(xs)) — `energy` (NaN where no converged extremal), `converged`,
    `residual` — indexed [j, i]; `points` (one dict per grid point, as in the JSON), `status`
    ("completed", "incomplete", "stopped"), `message`, `json`. With `out`, each converged point's
    extremal is in out/extremals/ (`extremal_file`), loadable with nauplius.load or as a guess."""

    def __init__(self, document, out=None):
        self.json = document
        self.status = document.get("status")
        self.message = document.get("message")
        self.completed = self.status == "completed"
        self.out = out
        x_axis, y_axis = document["axes"]
        self.axes = (x_axis["name"], y_axis["name"])
        nx, ny = x_axis["count"], y_axis["count"]
        self.points = document["points"]
        self.xs = _np.array([p["values"][0] for p in self.points[:nx]], dtype=float)
        self.ys = _np.array([self.points[j * nx]["values"][1] for j in range(ny)], dtype=float)
        self.energy = _np.full((ny, nx), _math.nan)
        self.converged = _np.zeros((ny, nx), dtype=bool)
        self.residual = _np.full((ny, nx), _math.nan)
        for p in self.points:
            j, i = p["j"], p["i"]
            self.converged[j, i] = bool(p["converged"])
            self.residual[j, i] = p["residual"]
            if p["converged"]:
                self.energy[j, i] = p["energy"]

    def to_json(self, indent=2):
        return _json.dumps(self.json, indent=indent)

    def save(self, path):
        """Writes the JSON of to_json() to `path` (whole or not at all)."""
        _save_whole(self.to_json(), path)

    def __repr__(self):
        return (f"AtlasResult(axes={self.axes!r}, shape={self.energy.shape}, "
                f"status={self.status!r})")


def _grid_text(grid):
    # "X=-1:1:41, Y=-1:1:41", or {"X": (-1, 1, 41), "Y": (-1, 1, 41)}.
    if isinstance(grid, str):
        return grid
    if not isinstance(grid, _collections_abc.Mapping) or len(grid) != 2:
        raise ValueError("grid: expected 'X=FROM:TO:COUNT, Y=FROM:TO:COUNT' or "
                         "{'X': (from, to, count), 'Y': (from, to, count)}")
    parts = []
    for name, axis in grid.items():
        try:
            start, stop, count = axis
        except (TypeError, ValueError):
            raise ValueError(f"grid: axis {name!r} needs (from, to, count), got {axis!r}") from None
        parts.append(f"{name}={_value_text(start, name)}:{_value_text(stop, name)}:"
                     f"{_count(count, name + ' count', 1, 1001)}")
    return ", ".join(parts)


def atlas(bc, *, grid, T=None, box=None, nodes=None, out=None, tile=8, check_every=2,
          max_rounds=100, rotation=True, second_order=False, starts=128, seed=1, threads=2, max_seconds=0.0,
          rtol=_nauplius.default_shoot_rtol, atol=_nauplius.default_shoot_atol, progress=None):
    """The energy over a grid of targets, as `nauplius atlas`: `bc` names the two axes as
    values ("x(T)=X, y(T)=Y, phi(T)=phi(0), stroke"), `grid` gives them ("X=-1:1:41,
    Y=-1:1:41" or a dict). `out`: a folder that makes the run resumable (run again with the
    same arguments to continue) and receives atlas.csv, atlas.json and extremals/.
    check_every: the global search also checks every K-th site of a tile along each axis
    (1: every site; 0: only each tile's seed), as `--check-every`.
    progress: as in shoot(), with dicts {"stage": "tiles"|"rounds"|"points", "done", "total",
    "solved_sites", "sites", "elapsed", "eta" (None while unknown)}."""
    if not isinstance(bc, str):
        raise ValueError(f"bc: expected the boundary-condition text, got {bc!r}")
    horizon = None if T is None else _value_text(T, "T")
    folder = "" if out is None else _os.fspath(out)
    with _progress_reporter(progress) as report:
        document = _nauplius.atlas(
            bc, _grid_text(grid), horizon, _optional_flag(box, "box"),
            None if nodes is None else _count(nodes, "nodes", 1, 10000), folder,
            _count(tile, "tile", 1, 1001), _count(check_every, "check_every", 0, 1001),
            _count(max_rounds, "max_rounds", 0, 1000),
            bool(rotation), bool(second_order), _count(starts, "starts", 1, 100000),
            _count(seed, "seed", 0, 2**32 - 1), _count(threads, "threads", 1, 64),
            _real(max_seconds, "max_seconds"), _real(rtol, "rtol"), _real(atol, "atol"),
            _EXAMPLES, report)
    return AtlasResult(_json.loads(document), out)


def flow(q0, p0, T=2 * _math.pi, sensitivities=False, samples=200,
         rtol=_nauplius.default_flow_rtol, atol=_nauplius.default_flow_atol, method="adams"):
    """The normal flow from (q0, p0) over [0, T], as `nauplius flow`: a dict with qT, pT, H0,
    H_drift, energy, energy_quadrature, trajectory ((samples+1, 14): t, q, p, u1, u2, H) and
    with sensitivities the state-transition matrix stm (10, 10), row i = dz_i(T)/dz_j(0)."""
    samples = _count(samples, "samples", 1, 10_000_000)
    return _nauplius.flow(_np.asarray(q0, dtype=float), _np.asarray(p0, dtype=float),
                          float(T), bool(sensitivities), samples, rtol, atol, method)


def simulate(legs, t=None, q0=(0.0, 0.0, 0.0), samples=50, rotational_resistance="default",
             rtol=_nauplius.default_flow_rtol, atol=_nauplius.default_flow_atol):
    """Swimming with prescribed, piecewise-linear leg angles, as `nauplius simulate`, for 1 to
    6 legs. `legs`: "triangle" (the paper's stroke), a CSV file (columns t, theta1 ... thetaN)
    or an array of shape (m, N): the N leg angles at the m breakpoint times `t`. q0: the
    body's (x, y, phi) at the start. rotational_resistance: M33 of the model, "default"
    ("paper" for N <= 3, "derived" for N >= 4), "paper" (2), "derived" (2N/3, docs/model.md
    §10) or a number > N/2. Returns a dict: legs, rotational_resistance, qT, energy,
    net_rotation, net_displacement, T, steps, and with samples > 0 per linear piece "columns"
    and "trajectory" (an array of rows t, x, y, phi, theta1..N, u1..N). An integration that
    fails raises RuntimeError with its reason."""
    file = example = ""
    times = _np.zeros(0)
    angles = _np.zeros((0, 0))
    if isinstance(legs, str) and legs == "triangle":
        example = legs
    elif isinstance(legs, (str, _os.PathLike)):
        file = _os.fspath(legs)
    else:
        try:
            angles = _np.asarray(legs, dtype=float)
        except (TypeError, ValueError):
            raise ValueError(f"legs: expected \"triangle\", a CSV file or an (m, N) array of "
                             f"angles, got {type(legs).__name__}") from None
        if angles.ndim == 1:
            angles = angles[:, None]
        if angles.ndim != 2:
            raise ValueError(f"legs: expected an (m, N) array of angles, got shape {angles.shape}")
        if t is None:
            raise ValueError("t: the breakpoint times of the leg angles are required")
        try:
            times = _np.asarray(t, dtype=float).ravel()
        except (TypeError, ValueError):
            raise ValueError(f"t: expected numbers, got {type(t).__name__}") from None
    if t is not None and (file or example):
        raise ValueError("t: only with an array of leg angles")
    if not isinstance(rotational_resistance, str):
        rotational_resistance = _value_text(rotational_resistance, "rotational_resistance")
    try:
        pose = _np.asarray(q0, dtype=float).ravel()
    except (TypeError, ValueError):
        raise ValueError(f"q0: expected (x, y, phi), got {q0!r}") from None
    summary, columns, trajectory = _nauplius.simulate(
        file, example, times, angles, pose, _count(samples, "samples", 0, 100000),
        rotational_resistance, _real(rtol, "rtol"), _real(atol, "atol"))
    result = _json.loads(summary)
    if result["status"] != "ok":
        raise RuntimeError(result["reason"])
    if len(trajectory):
        result["columns"] = list(columns)
        result["trajectory"] = _np.asarray(trajectory, dtype=float)
    return result


def brackets(state):
    """At state = (phi, theta1, theta2) (x = y = 0), as `nauplius brackets`: F1..F10,
    det[F1..F5], the small growth vector and the singular set. With N != 2 legs, state =
    (phi, theta1, ..., thetaN): the control fields (columns of "control_fields", (3+N, N)),
    the small growth vector and whether it reaches full rank (docs/model.md §10)."""
    try:
        values = [float(v) for v in state]
    except (TypeError, ValueError):
        raise ValueError(f"brackets: state must be numbers (phi, theta1, ...), got {state!r}") from None
    if not all(_math.isfinite(v) for v in values):
        raise ValueError(f"brackets: state values must be finite, got {values!r}")
    if len(values) != 3:
        return _nauplius.many_leg_brackets(_np.asarray(values, dtype=float))
    return _nauplius.brackets(*values)
