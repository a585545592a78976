"""The Python module against the command line (same inputs → the same JSON values, to the
last digit) and against independent values (closed forms, the energy identity)."""
import html
import json
import math
import os
import re
import subprocess
import sys
import time

import numpy as np
import pytest

import nauplius

CLI = os.environ.get("NAUPLIUS_CLI", "nauplius")
EXAMPLES = os.environ.get("NAUPLIUS_PYTHON_EXAMPLES", "")
ROW_A = "x(T)=0.1, y(T)=0.1, stroke"


def cli_json(*args):
    run = subprocess.run([CLI, *args, "--json", "-"], capture_output=True, text=True)
    assert run.returncode in (0, 1), run.stderr
    return json.loads(run.stdout), run.returncode


def cli_error(*args):
    run = subprocess.run([CLI, *args], capture_output=True, text=True)
    return run.returncode, run.stderr.strip()


@pytest.fixture(scope="module")
def row_a():
    return nauplius.shoot(ROW_A)


def test_shoot_matches_cli_to_the_last_digit(row_a):
    doc, status = cli_json("shoot", "--bc", ROW_A)
    assert status == 0
    assert row_a.converged and doc["converged"]
    assert row_a.energy == doc["energy"]
    assert row_a.residual == doc["residual"]
    assert list(row_a.q0) == doc["q0"] and list(row_a.p0) == doc["p0"]
    assert [e["energy"] for e in row_a.extremals] == [e["energy"] for e in doc["extremals"]]


def test_second_order_verdict_matches_cli(row_a, tmp_path):
    # The verdict of docs/methods.md §M8 is in the Python result, in shoot's JSON and in
    # `analyze` of that JSON, from both front ends, with the same numbers.
    doc, _ = cli_json("shoot", "--bc", ROW_A)
    assert row_a.second_order == doc["second_order"]
    assert row_a.second_order["verdict"] == "local_min"
    path = tmp_path / "a.json"
    path.write_text(row_a.to_json())
    from_python = nauplius.analyze(row_a)
    from_file = nauplius.analyze(str(path))
    from_cli, status = cli_json("analyze", str(path))
    assert status == 0
    assert from_python["second_order"] == from_cli["second_order"] == from_file["second_order"]
    assert from_python["elastica_fit"] == from_cli["elastica_fit"]


def test_require_local_min_needs_the_second_order_test():
    with pytest.raises(ValueError, match="second_order"):
        nauplius.shoot(ROW_A, second_order=False, require_local_min=True)


def test_row_a_against_the_independent_value(row_a):
    # docs/model.md §8: three independent methods agree on 3.86826.
    assert abs(row_a.energy - 3.86826) < 1e-5


def test_arrays_have_the_documented_shapes(row_a):
    n = row_a.t.shape[0]
    assert n > 100
    assert row_a.q.shape == (n, 5) and row_a.p.shape == (n, 5) and row_a.u.shape == (n, 2)
    assert np.all(np.diff(row_a.t) >= 0) and row_a.t[0] == 0.0
    assert abs(row_a.t[-1] - 2 * math.pi) < 1e-12
    assert row_a.nodes.shape[1] == 11
    # The energy identity E = ∫|u|² dt on the dense samples (an independent quadrature).
    quadrature = np.trapz(np.sum(row_a.u ** 2, axis=1), row_a.t)
    assert abs(quadrature - row_a.energy) < 1e-4 * row_a.energy
    # The samples satisfy the BC: x(T), y(T) and periodic legs.
    assert abs(row_a.q[-1, 0] - 0.1) < 1e-9 and abs(row_a.q[-1, 1] - 0.1) < 1e-9
    assert np.allclose(row_a.q[-1, 3:5], row_a.q[0, 3:5], atol=1e-9)


def test_trajectory_samples_are_spaced_and_end_at_T(row_a):
    # docs/python.md: t holds the verification's samples (integrator steps and 32 samples per
    # segment), increasing by at least 1e-9·T (CVODES' first steps of ~1e-15 dropped), last T;
    # nodes has K + 1 rows for the K segments the solve used.
    dt = np.diff(row_a.t)
    assert dt.min() >= 1e-9 * row_a.T * (1 - 1e-12)
    assert row_a.t[0] == 0.0 and abs(row_a.t[-1] - row_a.T) <= 1e-12
    assert row_a.nodes.shape == (row_a.json["solve"]["segments"] + 1, 11)


def test_to_json_round_trips(row_a):
    assert json.loads(row_a.to_json())["energy"] == row_a.energy


def test_load_round_trips_a_saved_extremal(row_a, tmp_path):
    # docs/python.md: load() gives the saved document back, with the trajectory integrated
    # again from the saved nodes (independently of the run that wrote it).
    path = tmp_path / "a.json"
    path.write_text(row_a.to_json())
    loaded = nauplius.load(path)
    assert json.loads(loaded.to_json()) == json.loads(row_a.to_json())
    assert loaded.energy == row_a.energy and loaded.converged
    assert loaded.q.shape[1] == 5 and len(loaded.t) > 10
    assert abs(loaded.t[-1] - row_a.T) <= 1e-12
    assert np.abs(loaded.q[-1] - row_a.qT).max() <= 1e-8
    assert nauplius.plot(loaded) is not None


def test_load_reads_a_sweep_and_refuses_other_files(tmp_path):
    result = nauplius.sweep(ROW_A, vary="x(T)", from_=0.1, to=0.12, steps=2)
    path = tmp_path / "s.json"
    path.write_text(result.to_json())
    loaded = nauplius.load(str(path))
    assert isinstance(loaded, nauplius.SweepResult)
    assert json.loads(loaded.to_json()) == json.loads(result.to_json())
    (tmp_path / "bad.json").write_text("[1, 2]")
    with pytest.raises(ValueError, match="not a JSON result"):
        nauplius.load(tmp_path / "bad.json")
    (tmp_path / "other.json").write_text('{"x": 1}')
    with pytest.raises(ValueError, match="neither a shoot nor a sweep"):
        nauplius.load(tmp_path / "other.json")
    with pytest.raises(ValueError):
        nauplius.load(tmp_path / "missing.json")


def test_load_refuses_an_extremal_that_does_not_reverify(row_a, tmp_path):
    document = json.loads(row_a.to_json())
    document["energy"] *= 1.001  # edited by hand: the nodes no longer give this energy
    path = tmp_path / "edited.json"
    path.write_text(json.dumps(document))
    with pytest.raises(ValueError, match="does not re-verify"):
        nauplius.load(path)


def test_keyword_targets_build_the_same_problem():
    a = nauplius.bc_text("stroke", {"x(T)": 0.1, "y(T)": 0.1})
    assert a == "stroke, x(T)=0.1, y(T)=0.1"
    with pytest.raises(ValueError):
        nauplius.bc_text("stroke", {"x(T)": float("nan")})


def test_guess_from_an_extremal_solves_locally(row_a):
    again = nauplius.shoot(ROW_A, guess=row_a)
    assert again.converged and again.status == "converged"
    assert abs(again.energy - row_a.energy) < 1e-9 * row_a.energy
    assert again.json.get("search") is None


@pytest.mark.parametrize("bc", ["x(T)=0.1, y(T)=0.1, strok", "x(T)=0.1, x(T)=0.2, stroke",
                                "phi(T)=((((1", "x(T)=1 .5"])
def test_bad_input_raises_value_error_with_the_cli_message(bc):
    status, message = cli_error("shoot", "--bc", bc)
    assert status == 2
    with pytest.raises(ValueError) as error:
        nauplius.shoot(bc)
    assert message == "nauplius: error: " + str(error.value)


def test_bad_options_raise_value_error():
    with pytest.raises(ValueError):
        nauplius.shoot(ROW_A, threads=0)
    with pytest.raises(ValueError):
        nauplius.shoot(ROW_A, rtol=-1.0)
    with pytest.raises(ValueError):
        nauplius.shoot(case="no-such-case")
    with pytest.raises(ValueError):
        nauplius.flow([0, 0, 0], [0, 0, 0, 0, 0])


def test_wrong_argument_types_name_the_keyword_and_the_type():
    # Never pybind11's signature dump with internal names.
    for call, keyword in [(lambda: nauplius.shoot(ROW_A, nodes=2.5), "nodes"),
                          (lambda: nauplius.shoot(5), "bc"),
                          (lambda: nauplius.shoot(ROW_A, seed="1"), "seed"),
                          (lambda: nauplius.shoot(ROW_A, rtol="tight"), "rtol"),
                          (lambda: nauplius.shoot(ROW_A, box="yes"), "box"),
                          (lambda: nauplius.sweep(ROW_A, vary="x(T)", from_=0.1, to=0.2,
                                                  steps=2.0), "steps"),
                          (lambda: nauplius.atlas("x(T)=X, y(T)=Y, stroke",
                                                  grid="X=0:1:2, Y=0:1:2", max_seconds="1"),
                           "max_seconds")]:
        with pytest.raises(TypeError) as error:
            call()
        message = str(error.value)
        assert message.startswith(keyword + ":"), message
        assert "expected" in message and "case_name" not in message and "Optional" not in message


def test_results_save_and_load_back(row_a, tmp_path):
    path = tmp_path / "row_a.json"
    row_a.save(path)
    again = nauplius.load(path)
    assert again.energy == row_a.energy and again.bc == row_a.bc
    with pytest.raises(ValueError, match="cannot write"):
        row_a.save(tmp_path / "no-such-folder" / "x.json")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["row_a.json"]


def test_no_convergence_is_a_value_not_an_exception(row_a):
    # A far target (its far-target stages need seconds) cut at 0.5 s: no verified extremal yet.
    stopped = nauplius.shoot("x(T)=0.4, y(T)=2.0, stroke, phi(T)=phi(0)", max_seconds=0.5)
    assert not stopped.converged
    assert stopped.status == "stopped"
    assert json.loads(stopped.to_json())["cut_short"] is True
    few = nauplius.shoot("x(T)=0.3, y(T)=0.1, stroke", guess=row_a, max_iterations=1, nodes=20)
    assert not few.converged and few.status == "not_converged"


def test_sweep_locates_the_verdict_change_at_a_fold():
    # The elastica's second extremal swept in y(T) downwards turns back at a fold: the verdict
    # changes there (local_min -> not_min), located along the branch below every point of the
    # path (the fold is where the branch's y(T) is lowest), the same in both front ends.
    data = os.path.join(os.path.dirname(__file__), "..", "data", "elastica_second_extremal.json")
    with open(data) as f:
        start = json.load(f)
    bc = "x(T)=0.1, y(T)=0.5, phi(T)=phi(0), stroke"
    result = nauplius.sweep(bc, vary="y(T)", from_=0.5, to=0.1, steps=10, max_points=12,
                            probe_every=0, start=start)
    assert len(result.folds) == 1
    events = result.verdict_events
    assert len(events) == 1
    event = events[0]
    assert event["located"] and event["at_fold"], event["note"]
    assert (event["before"], event["after"]) == ("local_min", "not_min")
    assert event["value"] <= min(p["value"] for p in result.points) + 1e-12
    assert all("second_order" in p for p in result.points)
    doc, _ = cli_json("sweep", "--bc", bc, "--vary", "y(T)", "--from", "0.5", "--to", "0.1",
                      "--steps", "10", "--max-points", "12", "--probe-every", "0",
                      "--from-solution", data)
    assert doc["verdict_events"] == events


def test_box_sweep_reaches_the_values_next_to_the_loop_branchs_end():
    # docs/box.md, "Gaps filled along the branch": just past 2π/3 the shooting at fixed Δφ is
    # nearly singular; the sweep reaches 2.10, by the box search or along the branch from 2.11
    # where the search fails. Independent value: the
    # interior-point transcription's Richardson limit at 2.10 from N = 200 and 400 (4.82892,
    # 4.82767; docs/box.md), 4.82725, to its 5-digit inputs' 1e-5 relative.
    bc = "phi(0)=0, phi(T)=2.12"
    result = nauplius.sweep(bc, vary="phi(T)", from_=2.12, to=2.10, steps=2, box=True,
                            second_order=False)
    assert result.completed, result.reason
    limit = 4.82767 - (4.82892 - 4.82767) / 3
    assert abs(result.energies[-1] - limit) <= 1e-5 * limit
    doc, _ = cli_json("sweep", "--bc", bc, "--vary", "phi(T)", "--from", "2.12", "--to", "2.10",
                      "--steps", "2", "--box", "--no-second-order")
    assert [p["energy"] for p in doc["grid"]] == list(result.energies)


def test_rotation_sweep_follows_the_closed_form():
    # Without the box: E = 9Δφ²/(4π) (docs/model.md (8.1)), independent of the solver.
    result = nauplius.sweep("phi(0)=0, phi(T)=0.5", vary="phi(T)", from_=0.5, to=1.5, steps=4)
    assert result.completed
    exact = 9 * result.values ** 2 / (4 * math.pi)
    assert np.allclose(result.energies, exact, rtol=1e-8)
    doc, _ = cli_json("sweep", "--bc", "phi(0)=0, phi(T)=0.5", "--vary", "phi(T)",
                      "--from", "0.5", "--to", "1.5", "--steps", "4")
    assert [g["energy"] for g in doc["grid"]] == [g["energy"] for g in result.grid]
    # The diagonal rotation is a minimum for every Δφ (the closed form is the global one):
    # every grid point certified, no verdict change, in both front ends.
    assert all(g["second_order"]["verdict"] == "local_min" for g in result.grid)
    assert result.verdict_events == [] and doc["verdict_events"] == []
    # Without the verdicts (second_order=False, --no-second-order): the same branch, no verdicts.
    plain = nauplius.sweep("phi(0)=0, phi(T)=0.5", vary="phi(T)", from_=0.5, to=1.5, steps=4,
                           second_order=False)
    bare, _ = cli_json("sweep", "--bc", "phi(0)=0, phi(T)=0.5", "--vary", "phi(T)",
                       "--from", "0.5", "--to", "1.5", "--steps", "4", "--no-second-order")
    assert list(plain.energies) == list(result.energies)
    assert all(g.get("second_order") is None for g in plain.grid + bare["grid"])


def test_flow_matches_cli_and_its_own_energy_identity():
    q0, p0 = [0, 0, 0.3, 1.0, 4.0], [0.1, -0.2, 0.5, 0.3, -0.4]
    f = nauplius.flow(q0, p0, T=3.0, sensitivities=True)
    doc, _ = cli_json("flow", "--q0", "0,0,0.3,1.0,4.0", "--p0", "0.1,-0.2,0.5,0.3,-0.4",
                      "--T", "3", "--sensitivities")
    assert list(f["qT"]) == doc["qT"] and list(f["pT"]) == doc["pT"]
    assert np.array_equal(f["stm"], np.array(doc["stm"]))
    assert abs(f["energy"] - f["energy_quadrature"]) < 1e-8 * f["energy"]
    assert f["trajectory"].shape == (201, 14)
    # The state-transition matrix of a Hamiltonian flow is symplectic: Φᵀ J Φ = J.
    j = np.block([[np.zeros((5, 5)), np.eye(5)], [-np.eye(5), np.zeros((5, 5))]])
    phi = f["stm"]
    assert np.abs(phi.T @ j @ phi - j).max() < 1e-7


def test_brackets_match_cli_and_the_paper_growth_vectors():
    b = nauplius.brackets((0.2, 1.0, 4.0))
    doc, _ = cli_json("brackets", "--at", "0.2,1.0,4.0")
    assert b["det"] == doc["det"] and b["growth_vector"] == doc["growth_vector"]
    assert list(b["fields"]["F3"]) == doc["fields"]["F3"]
    # On S2 (θ1 = θ2) the growth vector is (2,2,3,4,5) (docs/model.md (4.5)).
    assert nauplius.brackets((0.0, 1.0, 1.0))["growth_vector"] == [2, 2, 3, 4, 5]
    assert nauplius.brackets((0.0, 1.0, 1.0 + 2 * math.atan(2)))["set"] == "S1"


def test_abnormal_verify_matches_cli():
    doc, _ = cli_json("abnormal", "verify")
    mine = nauplius.abnormal.verify()
    assert mine["findings"] == doc["findings"]
    assert [c["holds"] for c in mine["curves"]] == [c["holds"] for c in doc["curves"]]


def test_plot_draws_six_panels(row_a, tmp_path):
    figure = nauplius.plot(row_a, str(tmp_path / "a.png"))
    # Six panels and the costates' second y axis on the last.
    assert len(figure.axes) == 7 and (tmp_path / "a.png").stat().st_size > 1000
    assert figure.axes[6].get_ylabel() == "p"


def test_plots_draw_into_given_axes(row_a, tmp_path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(2, 4, figsize=(16, 7))  # two spare panels the caller keeps
    drawn = nauplius.plot(row_a, axes=axes[:, :3])
    assert drawn is fig and len(fig.axes) == 9  # and the costates' second y axis
    # The path panel holds the trajectory's (x, y), the other panels theirs.
    x, y = axes[0, 0].lines[0].get_data()
    assert np.allclose(x, row_a.q[:, 0]) and np.allclose(y, row_a.q[:, 1])
    assert not axes[0, 3].lines and not axes[1, 3].lines
    with pytest.raises(ValueError, match="six"):
        nauplius.plot(row_a, axes=axes[0])
    s = nauplius.sweep("phi(0)=0, phi(T)=0", vary="phi(T)", from_=0, to=1, steps=2)
    fig2, ax = plt.subplots()
    assert nauplius.plot_sweep(s, str(tmp_path / "s.png"), ax=ax) is fig2
    values, energies = ax.lines[0].get_data()
    assert np.allclose(energies, 9 * np.asarray(values) ** 2 / (4 * math.pi), rtol=1e-8, atol=1e-12)
    assert (tmp_path / "s.png").stat().st_size > 1000
    with pytest.raises(ValueError, match="Axes"):
        nauplius.plot_sweep(s, ax="left")
    plt.close("all")


def test_plot_draws_one_panel_into_an_axes_and_keys_only_what_it_draws(row_a):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, (left, right) = plt.subplots(1, 2)
    assert nauplius.plot(row_a, ax=right, panel="theta1") is fig
    t, theta1 = max((line.get_data() for line in right.lines), key=lambda d: len(d[0]))
    assert np.allclose(t, row_a.t) and np.allclose(theta1, row_a.q[:, 3])
    assert not left.lines  # the caller's other Axes untouched
    nauplius.plot(row_a, ax=left)  # the body path by default
    x, y = left.lines[0].get_data()
    assert np.allclose(x, row_a.q[:, 0]) and np.allclose(y, row_a.q[:, 1])
    with pytest.raises(ValueError, match="panel must be one of path"):
        nauplius.plot(row_a, ax=left, panel="velocity")
    with pytest.raises(ValueError, match="either axes"):
        nauplius.plot(row_a, ax=left, axes=[left])
    # Row (a) has no boundary arc: no key of any panel names one.
    label = nauplius.figure_spec()["style"]["boundary_arc_label"]
    figure = nauplius.plot(row_a)
    for a in figure.axes:
        legend = a.get_legend()
        texts = [t.get_text() for t in legend.get_texts()] if legend else []
        assert label not in texts
    plt.close("all")


@pytest.mark.parametrize("script,args,after", [("elastica.py", [], []),
                                               ("energy_map.py", ["3"], ["0.3"]),
                                               ("phi_sweep.py", ["4"], []),
                                               ("devine_phases.py", ["6"], ["100"])])
def test_examples_run(script, args, after, tmp_path):
    if not EXAMPLES:
        pytest.skip("NAUPLIUS_PYTHON_EXAMPLES not set")
    figure = str(tmp_path / "figure.png")
    run = subprocess.run([sys.executable, os.path.join(EXAMPLES, script), *args, figure, *after],
                         capture_output=True, text=True, cwd=tmp_path)
    assert run.returncode == 0, run.stdout + run.stderr
    assert os.path.getsize(figure) > 1000


@pytest.fixture(scope="module")
def rotation_box(tmp_path_factory):
    """The rotation row with the box, solved once by the command line (JSON and its SVG
    figure) and loaded back in Python (re-verified from the saved nodes)."""
    folder = tmp_path_factory.mktemp("rotation")
    run = subprocess.run([CLI, "shoot", "--case", "rotation", "--json", str(folder / "r.json"),
                          "--plot", str(folder / "r.svg")], capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    return nauplius.load(folder / "r.json"), (folder / "r.svg").read_text()


def test_rotation_with_the_box_is_a_verified_multi_arc_extremal(rotation_box):
    # docs/box.md (B9): the rotation row of docs/model.md §8 with the box; a peer's value is
    # 73.46 (examples/rotation.json), the paper's 107.735.
    e, _ = rotation_box
    assert e.converged and e.energy <= 73.47
    document = json.loads(e.to_json())
    assert document["box_violation"] <= 1e-9
    assert any(arc["kind"] == "boundary" for arc in document["arcs"])
    assert all(m["eta_min"] >= 0 for m in document["multipliers"]["boundary_arcs"])
    assert all(m["value"] >= 0 for m in document["multipliers"]["endpoints"])
    # Its second-order verdict on the box's critical cone (docs/methods.md (M8.7)): δθ ≡ 0 on
    # every boundary arc, δθ = 0 at each end face (both legs start and end on faces here).
    so = e.second_order
    assert so["verdict"] == "local_min", so["reason"]
    assert so["held_arcs"] == sum(arc["kind"] == "boundary" for arc in document["arcs"])
    assert so["held_ends"] == len(document["end_faces"]) == 4
    # The figure marks boundary arcs (thick orange in the leg plane and the leg angles): the
    # samples it marks are those with a leg on a face of the box — on θ₁(t) those of θ₁.
    from nauplius._plot import boundary_samples
    resting = boundary_samples(e)
    assert 0 < resting.sum() < len(e.t)
    faces = np.array([0, np.pi, np.pi, 2 * np.pi])
    legs = e.q[resting][:, [3, 3, 4, 4]]
    assert np.abs(legs - faces).min(axis=1).max() <= 1e-8
    for leg, column, bounds in (("theta1", 3, [0, np.pi]), ("theta2", 4, [np.pi, 2 * np.pi])):
        own = boundary_samples(e, leg)
        distance = np.abs(e.q[own][:, [column]] - np.array(bounds)).min(axis=1)
        assert own.any() and distance.max() <= 1e-8, leg
    figure = nauplius.plot(e)
    orange = nauplius.figure_spec()["style"]["boundary_arc_color"]
    for panel in (2, 3, 4):  # the leg plane, θ₁(t), θ₂(t)
        marked = [line for line in figure.axes[panel].lines if line.get_color() == orange]
        assert len(marked) == 1, panel


_NUMBER = re.compile(r"[-−+]?[0-9.]+(e[-+]?[0-9]+)?")


def _svg_panels(svg, titles):
    """The words of each panel of a gnuplot SVG figure (tick numbers left out): gnuplot
    writes a panel's axis labels and key entries, then its title."""
    texts = [html.unescape(t).strip() for t in re.findall(r"<text[^>]*>([^<]*)</text>", svg)]
    texts = [t for t in texts if t and not _NUMBER.fullmatch(t)]
    panels, words = [], set()
    for text in texts[1:]:  # the first is the figure's title
        words.add(text)
        if text in titles:
            panels.append((text, words))
            words = set()
    return panels


def _matplotlib_panels(figure, count):
    panels = []
    for ax in figure.axes[:count]:
        words = {ax.get_title(), ax.get_xlabel(), ax.get_ylabel()}
        for twin in ax.get_shared_x_axes().get_siblings(ax):
            words.add(twin.get_ylabel())
        if ax.get_legend():
            words |= {t.get_text() for t in ax.get_legend().get_texts()}
        panels.append((ax.get_title(), words - {""}))
    return panels


def test_cli_and_python_figures_show_the_same_panels(rotation_box, tmp_path):
    # docs/cli.md "Figures": both front ends draw the library's figure specification. The
    # command line's SVG (gnuplot's own SVG keeps text as text) and the matplotlib figure
    # have the same panels in the same order, each with the same title, axis labels and key.
    spec = nauplius.figure_spec()
    e, svg = rotation_box
    titles = [p["title"] for p in spec["extremal"]]
    cli = _svg_panels(svg, set(titles))
    python = _matplotlib_panels(nauplius.plot(e), len(titles))
    assert [t for t, _ in cli] == titles == [t for t, _ in python]
    for (title, words), (_, theirs), panel in zip(cli, python, spec["extremal"]):
        assert words == theirs, title
        assert {panel["x_label"], panel["y_label"]} <= words
        assert {c["label"] for c in panel["curves"]} <= words
    assert "θ₁ (rad)" in cli[2][1] and "boundary arc" in cli[2][1] and "start" in cli[0][1]
    # The sweep figure: the energy curve and the sample leg paths, labelled by their values.
    bc, out = "phi(0)=0, phi(T)=0", tmp_path / "s.json"
    run = subprocess.run([CLI, "sweep", "--bc", bc, "--vary", "phi(T)", "--from", "0", "--to",
                          "1", "--steps", "4", "--json", str(out), "--plot",
                          str(tmp_path / "s.svg")], capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    sweep = nauplius.load(out)
    titles = [p["title"] for p in spec["sweep"]]
    cli = _svg_panels((tmp_path / "s.svg").read_text(), set(titles))
    python = _matplotlib_panels(nauplius.plot_sweep(sweep), len(titles))
    assert [t for t, _ in cli] == titles == [t for t, _ in python]
    assert cli[0][1] == python[0][1] and "phi(T)" in cli[0][1]
    assert cli[1][1] == python[1][1]
    labels = {f"phi(T) = {legs['value']:.4g}" for legs in sweep.json["sample_legs"]}
    assert len(labels) == spec["sweep_leg_paths"] and labels <= cli[1][1]


def test_conjugate_times_are_marked_on_the_time_panels(row_a):
    # Drawn from the extremal's second-order verdict: inside (0, T] only.
    e = row_a
    saved = e.second_order
    try:
        e.second_order = dict(saved or {}, conjugate_times=[1.0, 2.5, e.T + 1.0])
        figure = nauplius.plot(e)
    finally:
        e.second_order = saved
    spec = nauplius.figure_spec()
    green = spec["style"]["conjugate_time_color"]
    for ax, panel in zip(figure.axes, spec["extremal"]):
        at = sorted(line.get_xdata()[0] for line in ax.lines if line.get_color() == green)
        assert at == ([1.0, 2.5] if panel["conjugate_times"] else []), panel["name"]


def test_numpy_numbers_are_numbers():
    # docs/python.md: NumPy scalars wherever numbers are meant.
    a = nauplius.bc_text("stroke", {"x(T)": np.float64(0.1), "y(T)": np.int64(0)})
    b = nauplius.bc_text("stroke", {"x(T)": 0.1, "y(T)": 0})
    assert a == b
    assert nauplius.bc_text(None, {"x(T)": np.float32(0.5)}) == "x(T)=0.5"
    with pytest.raises(ValueError, match="targets"):
        nauplius.bc_text("stroke", [1, 2])
    with pytest.raises(ValueError, match="samples"):
        nauplius.flow([0, 0, 0, 1, 4], [0, 0, 1, 0.1, 0.2], samples=0)
    with pytest.raises(ValueError, match="samples"):
        nauplius.flow([0, 0, 0, 1, 4], [0, 0, 1, 0.1, 0.2], samples=2.5)
    assert nauplius.flow([0, 0, 0, 1, 4], [0, 0, 1, 0.1, 0.2], samples=np.int64(3))["trajectory"].shape[0] == 4
    with pytest.raises(ValueError, match="finite"):
        nauplius.brackets((math.nan, 1, 4))
    assert isinstance(nauplius.__version__, str) and nauplius.__version__


def test_guess_files_are_read_by_the_clis_reader(tmp_path):
    # A missing file, a FIFO, /dev/zero: ValueError at once (docs/guarantees.md, "Files").
    with pytest.raises(ValueError, match="guess file"):
        nauplius.shoot(ROW_A, guess=str(tmp_path / "missing.json"))
    fifo = tmp_path / "fifo"
    os.mkfifo(fifo)
    with pytest.raises(ValueError, match="guess file"):
        nauplius.shoot(ROW_A, guess=str(fifo))
    with pytest.raises(ValueError, match="guess file"):
        nauplius.shoot(ROW_A, guess="/dev/zero")


def test_atlas_matches_cli_and_cold_starts(tmp_path):
    bc, grid = "x(T)=X, y(T)=Y, phi(T)=phi(0), stroke", "X=0.1:0.3:2, Y=-0.3:0.3:3"
    a = nauplius.atlas(bc, grid={"X": (0.1, 0.3, 2), "Y": (np.float64(-0.3), 0.3, np.int64(3))},
                       out=tmp_path / "run")
    assert a.completed and a.energy.shape == (3, 2) and a.converged.all()
    assert np.allclose(a.xs, [0.1, 0.3]) and np.allclose(a.ys, [-0.3, 0.0, 0.3])
    doc, status = cli_json("atlas", "--bc", bc, "--grid", grid)
    assert status == 0
    assert [p["energy"] for p in doc["points"]] == [p["energy"] for p in a.points]
    # The mirror images y ↦ −y are one site rotated two ways, each verified on its own problem.
    assert math.isclose(a.energy[0, 1], a.energy[2, 1], rel_tol=1e-12)
    # An independent cold start at one point (the atlas may be lower, never higher).
    cold = nauplius.shoot(f"x(T)=0.3, y(T)=0.3, phi(T)=phi(0), stroke", second_order=False)
    assert a.energy[2, 1] <= cold.energy * (1 + 1e-8)
    saved = nauplius.load(str(tmp_path / "run" / a.points[5]["extremal_file"]))
    assert math.isclose(saved.energy, a.energy[2, 1], rel_tol=1e-12)
    with pytest.raises(ValueError, match="grid"):
        nauplius.atlas(bc, grid="X=0:1:3")
    with pytest.raises(ValueError, match="does not appear"):
        nauplius.atlas(bc, grid="X=0:1:3, Z=0:1:3")


def test_progress_callback_sees_honest_counts_and_can_stop_the_run():
    seen = []
    e = nauplius.shoot(case="elastica", progress=seen.append, second_order=False)
    assert seen and e.converged
    assert set(seen[0]) == {"stage", "done", "total", "converged", "best_energy", "elapsed",
                            "stage_eta"}
    for stage in {p["stage"] for p in seen}:
        counts = [p["done"] for p in seen if p["stage"] == stage]
        assert counts == sorted(counts) and all(p["done"] <= p["total"] for p in seen)
    assert [p["elapsed"] for p in seen] == sorted(p["elapsed"] for p in seen)
    # The last report's best is the search's best (the local solve's energy, to its tolerance).
    assert math.isclose(seen[-1]["best_energy"], e.energy, rel_tol=1e-8)
    assert all(p["best_energy"] is None for p in seen if p["converged"] == 0)

    class Enough(Exception):
        pass

    def stop_after_three(p):
        if p["done"] >= 3:
            raise Enough(p["stage"])

    started = time.monotonic()
    with pytest.raises(Enough):
        nauplius.shoot(case="elastica", progress=stop_after_three, starts=128)
    assert time.monotonic() - started < 30
    with pytest.raises(TypeError, match="progress"):
        nauplius.shoot(case="a", progress="yes")


def test_atlas_progress_reaches_every_site():
    seen = []
    a = nauplius.atlas("x(T)=X, y(T)=Y, phi(T)=phi(0), stroke", grid="X=0.1:0.3:2, Y=0:0:1",
                       progress=seen.append)
    assert a.completed and seen
    assert all(p["done"] <= p["total"] and p["solved_sites"] <= p["sites"] for p in seen)
    assert seen[-1]["solved_sites"] == seen[-1]["sites"] == 2
    assert [p["elapsed"] for p in seen] == sorted(p["elapsed"] for p in seen)
    with pytest.raises(TypeError, match="progress"):
        nauplius.atlas("x(T)=X, y(T)=0", grid="X=0.1:0.3:2", progress=1)


def test_sweep_progress_reports_its_points():
    seen = []
    s = nauplius.sweep("phi(0)=0, phi(T)=0", vary="phi(T)", from_=0, to=1, steps=4,
                       probe_every=0, progress=seen.append)
    assert s.completed and seen
    assert set(seen[0]) == {"stage", "done", "total", "value", "energy", "from", "to", "elapsed"}
    assert all(p["stage"] == "points" and 0 < p["done"] <= p["total"] for p in seen)
    assert [p["done"] for p in seen] == sorted(p["done"] for p in seen)
    assert [p["elapsed"] for p in seen] == sorted(p["elapsed"] for p in seen)
    # The rotation's closed form E = 9v²/(4π) (docs/model.md §8) at every reported point.
    assert all(math.isclose(p["energy"], 9 * p["value"] ** 2 / (4 * math.pi), rel_tol=1e-8,
                            abs_tol=1e-12) for p in seen)
    assert math.isclose(seen[-1]["value"], 1.0, rel_tol=1e-12)
    with pytest.raises(TypeError, match="progress"):
        nauplius.sweep("phi(0)=0, phi(T)=0", vary="phi(T)", from_=0, to=1, progress="yes")


@pytest.mark.parametrize("call, keyword", [
    (lambda: nauplius.shoot("x(T)=0.1, y(T)=0.1, stroke", T=-1), "T must"),
    (lambda: nauplius.shoot("x(T)=0.1, y(T)=0.1, stroke", threads=0), "threads must"),
    (lambda: nauplius.shoot("x(T)=0.1, y(T)=0.1, stroke", case="a"), "one of case and bc"),
    (lambda: nauplius.shoot("x(T)=0.1, y(T)=0.1, stroke", max_seconds=-1), "max_seconds must"),
    (lambda: nauplius.shoot("x(T)=0.1, y(T)=0.1, stroke", rtol=0), "rtol must"),
    (lambda: nauplius.sweep("phi(0)=0, phi(T)=0.5", vary="phi(T)", from_=0.5, to=0.5),
     "from_ and to must differ"),
    (lambda: nauplius.flow([0, 0, 0, 1, 4], [0.1, 0.2, 0.3, 0.4, 0.5], T=-1), "T must"),
])
def test_errors_name_the_keyword_argument_not_the_flag(call, keyword):
    # The library's checks are shared with the CLI; in Python they name the keyword.
    with pytest.raises(ValueError) as error:
        call()
    assert keyword in str(error.value) and "--" not in str(error.value), str(error.value)


def _body_velocity_numpy(phi, theta, u, m33):
    # docs/model.md (2.1), (2.2) written again from the text: M(α) d(x, y, φ)/dt = Σ u_i K_i.
    alpha = theta + phi
    s, c = np.sin(alpha), np.cos(alpha)
    m = np.array([[np.sum(1 + s * s), -np.sum(s * c), -np.sum(s)],
                  [-np.sum(s * c), np.sum(1 + c * c), np.sum(c)],
                  [-np.sum(s), np.sum(c), m33]])
    k = np.stack([s, -c, np.full_like(s, -2.0 / 3.0)])
    return np.linalg.solve(m, k @ u)


def _simulate_numpy(times, angles, m33, steps_per_piece=40):
    # Classical RK4 on each linear piece (u constant there), θ exact.
    pose = np.zeros(3)
    for j in range(len(times) - 1):
        h_piece = times[j + 1] - times[j]
        u = (angles[j + 1] - angles[j]) / h_piece
        h = h_piece / steps_per_piece
        for step in range(steps_per_piece):
            t0 = step * h

            def f(tau, q):
                return _body_velocity_numpy(q[2], angles[j] + u * tau, u, m33)

            k1 = f(t0, pose)
            k2 = f(t0 + h / 2, pose + h / 2 * k1)
            k3 = f(t0 + h / 2, pose + h / 2 * k2)
            k4 = f(t0 + h, pose + h * k3)
            pose = pose + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    return pose


@pytest.mark.parametrize("legs,m33", [(3, "paper"), (4, "derived"), (6, 3.5), (5, "default")])
def test_simulate_n_legs_matches_an_independent_integration(legs, m33):
    t = np.linspace(0.0, 2 * np.pi, 41)
    phases = 2 * np.pi * np.arange(legs) / legs
    angles = 0.6 * np.cos(t[:, None] + phases) + np.linspace(0.5, 2.5, legs)
    r = nauplius.simulate(angles, t=t, rotational_resistance=m33, rtol=1e-12, atol=1e-14)
    value = {"paper": 2.0, "derived": 2.0 * legs / 3.0, "default": 2.0 * legs / 3.0}.get(m33, m33)
    assert r["legs"] == legs and r["rotational_resistance"] == value
    pose = _simulate_numpy(t, angles, value)
    assert np.allclose(r["qT"][:3], pose, rtol=0, atol=1e-9), (r["qT"][:3], pose)
    assert np.allclose(r["qT"][3:], angles[-1], atol=1e-12)
    u = np.diff(angles, axis=0) / np.diff(t)[:, None]
    assert r["energy"] == pytest.approx(np.sum(u ** 2 * np.diff(t)[:, None]), rel=1e-12)
    assert r["trajectory"].shape[1] == 1 + 3 + 2 * legs


def test_simulate_one_leg_periodic_stroke_has_no_net_motion():
    # One leg: M⁻¹K = (4/9 sin α, −4/9 cos α, −1/9) (docs/model.md (2.4)) — d(x, y, φ) is an
    # exact differential of α, so a closed stroke returns the body to where it started.
    t = np.linspace(0.0, 2 * np.pi, 201)
    r = nauplius.simulate(1.0 + 0.7 * np.sin(t) + 0.3 * np.sin(2 * t), t=t)
    assert r["legs"] == 1
    assert abs(r["net_rotation"]) < 1e-9 and np.abs(r["net_displacement"]).max() < 1e-9


def test_simulate_reads_n_leg_files_and_refuses_bad_ones(tmp_path):
    good = tmp_path / "three.csv"
    good.write_text("t,theta1,theta2,theta3,note\n0,0.5,1,1.5,1\n1,0.7,1.2,1.1,2\n")
    r = nauplius.simulate(good)
    assert r["legs"] == 3 and r["qT"][3:] == [0.7, 1.2, 1.1]
    cli = cli_json("simulate", "--legs", str(good))[0]
    assert cli["qT"] == r["qT"]
    for text, message in (("t,theta2\n0,1\n1,2\n", "theta1"),
                          ("t," + ",".join(f"theta{i}" for i in range(1, 8)) + "\n" +
                           "0" + ",1" * 7 + "\n1" + ",2" * 7 + "\n", "at most 6 legs")):
        bad = tmp_path / "bad.csv"
        bad.write_text(text)
        with pytest.raises(ValueError, match=message):
            nauplius.simulate(bad)
    with pytest.raises(ValueError, match="rotational_resistance"):
        nauplius.simulate("triangle", rotational_resistance=-1)
    # The paper's M33 = 2 with four or more legs: M(α) singular where the legs align.
    t = np.array([0.0, 1.0])
    with pytest.raises(ValueError, match="singular for 4 legs"):
        nauplius.simulate(np.ones((2, 4)), t=t, rotational_resistance="paper")
    with pytest.raises(ValueError, match="t: the breakpoint times"):
        nauplius.simulate(np.zeros((3, 2)))


def _fields_numpy(q, legs, m33):
    # F_i = (M⁻¹K_i, e_i) from docs/model.md (2.1)–(2.3), written again here.
    alpha = q[3:] + q[2]
    s, c = np.sin(alpha), np.cos(alpha)
    m = np.array([[np.sum(1 + s * s), -np.sum(s * c), -np.sum(s)],
                  [-np.sum(s * c), np.sum(1 + c * c), np.sum(c)],
                  [-np.sum(s), np.sum(c), m33]])
    k = np.stack([s, -c, np.full(legs, -2.0 / 3.0)])
    return np.vstack([np.linalg.solve(m, k), np.eye(legs)])


@pytest.mark.parametrize("legs", [1, 3, 4, 6])
def test_brackets_of_n_legs_against_finite_differences(legs):
    rng = np.random.default_rng(legs)
    angles = rng.uniform(0, 2 * np.pi, legs + 1)
    b = nauplius.brackets(angles)
    q = np.concatenate([[0.0, 0.0], angles])
    m33 = 2.0 if legs <= 3 else 2.0 * legs / 3.0
    assert b["legs"] == legs and b["rotational_resistance"] == m33
    fields = _fields_numpy(q, legs, m33)
    assert np.allclose(b["control_fields"], fields, atol=1e-14)
    # First brackets [F_i, F_j] = DF_j F_i − DF_i F_j by central differences (error ~1e-11).
    h = 1e-6
    jac = np.stack([(_fields_numpy(q + h * e, legs, m33) - _fields_numpy(q - h * e, legs, m33))
                    / (2 * h) for e in np.eye(3 + legs)], axis=-1)
    pairs = [(i, j) for i in range(legs) for j in range(i + 1, legs)]
    brackets = [jac[:, j, :] @ fields[:, i] - jac[:, i, :] @ fields[:, j] for i, j in pairs]
    level2 = np.column_stack([fields] + brackets)
    sv = np.linalg.svd(level2, compute_uv=False)
    rank2 = int(np.sum(sv > 1e-6 * sv[0]))
    assert b["growth_vector"][0] == legs
    if legs > 1:
        assert b["growth_vector"][1] == rank2
    assert b["full_rank"] == (legs >= 2)
    if legs == 3:
        # With M33 = 2 (resistive-force theory's 2n/3 at n = 3) the three brackets are one
        # vector up to sign: [F1, F2] = −[F1, F3] = [F2, F3], so D² has dimension 4, not 6.
        assert rank2 == 4 and b["growth_vector"] == [3, 4, 6]
        assert np.allclose(brackets[0], -brackets[1], atol=1e-8)
        assert np.allclose(brackets[0], brackets[2], atol=1e-8)

