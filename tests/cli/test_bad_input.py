"""Hostile input and bad days (docs/guarantees.md), against the built `nauplius` program:

- a generated campaign: every subcommand × every option × a family of bad values, each run
  must end with exit status 0, 1 or 2 (never a signal), within its time limit, with exactly
  one line on standard error when it exits 2, and leave no file behind when it fails;
- regression tests for each finding of the audit (shell injection through --plot, nesting,
  overflowing sizes, silent reinterpretation, deadlines, outputs whole or absent, bounded
  input files)."""
import concurrent.futures
import itertools
import json
import os
import subprocess
import time

import pytest

CLI = os.environ.get("NAUPLIUS_CLI", "nauplius")
# A shoot JSON (row j, written by `nauplius shoot --case j --json`): the input of `analyze`.
SHOOT_JSON = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "data",
                          "second_order", "row_j_shoot.json")

# Values that are wrong for (nearly) every option: empty, blanks, not numbers, non-finite,
# overflowing, nested, embedded spaces and separators, control characters, huge.
BAD_VALUES = ["", "   ", "abc", "nan", "inf", "-inf", "1e400", "-1", "0", "2147483648",
              "-2147483649", "1 0", "1,,2", "(((1", "(" * 5000 + "1" + ")" * 5000, "1/0",
              "0x1A", "\u00e9", "1e-400", "x" * 5000, "\x01", "--json"]

# Per subcommand: a cheap valid invocation and the options to corrupt one at a time.
SUBCOMMANDS = {
    "shoot": (["--bc", "phi(0)=0, phi(T)=0.5", "--max-seconds", "5"],
              ["--bc", "--T", "--nodes", "--starts", "--seed", "--threads", "--shoot-best",
               "--energy-window", "--random-starts", "--max-seconds", "--max-iterations",
               "--rtol", "--atol", "--method", "--max-steps", "--case", "--guess", "--csv",
               "--plot", "--json"]),
    "sweep": (["--bc", "phi(0)=0, phi(T)=0.5", "--vary", "phi(T)", "--from", "0.5", "--to",
               "0.6", "--steps", "2", "--probe-every", "0", "--max-seconds", "5"],
              ["--vary", "--from", "--to", "--steps", "--probe-every", "--max-points",
               "--continuation", "--threads", "--rtol", "--from-solution", "--csv", "--json"]),
    "flow": (["--q0", "0,0,0,1,4", "--p0", "0,0,1,0.1,0.2"],
             ["--q0", "--p0", "--T", "--samples", "--rtol", "--atol", "--method",
              "--max-steps", "--sensitivity-method", "--csv", "--json"]),
    "simulate": (["--example", "triangle"],
                 ["--legs", "--example", "--q0", "--samples", "--rtol", "--csv", "--json"]),
    "brackets": (["--at", "0,1,4"], ["--at", "--json"]),
    "analyze": ([SHOOT_JSON, "--conjugate-horizon", "7"], ["--conjugate-horizon", "--json"]),
    "abnormal": (["flow", "--q0", "0,0,0,1,4", "--p0", "0,0,1,0.1,0.2", "--T", "1"],
                 ["--q0", "--p0", "--T", "--json"]),
}


def replace_option(arguments, option, value):
    out, i, replaced = [], 0, False
    while i < len(arguments):
        if arguments[i] == option:
            out += [option, value]
            i += 2
            replaced = True
        else:
            out.append(arguments[i])
            i += 1
    if not replaced:
        out += [option, value]
    return out


def campaign():
    cases = []
    for command, (base, options) in SUBCOMMANDS.items():
        for option, value in itertools.product(options, BAD_VALUES):
            arguments = replace_option(base, option, value)
            if option == "--case":  # exactly one of --case and --bc
                arguments = [a for a in arguments if a not in ("--bc", "phi(0)=0, phi(T)=0.5")]
            cases.append([command, *arguments])
    return cases


def run(arguments, cwd, timeout=60):
    started = time.perf_counter()
    result = subprocess.run([CLI, *arguments], capture_output=True, text=True, cwd=cwd,
                            timeout=timeout, errors="replace")
    return result, time.perf_counter() - started


def check_case(arguments, workdir):
    case_dir = os.path.join(workdir, str(abs(hash(tuple(arguments)))))
    os.makedirs(case_dir, exist_ok=True)
    try:
        result, seconds = run(arguments, case_dir)
    except subprocess.TimeoutExpired:
        return f"hang (> 60 s): {arguments!r}"
    if result.returncode not in (0, 1, 2):
        return f"exit {result.returncode}: {arguments!r}: {result.stderr[-300:]!r}"
    if result.returncode == 2:
        lines = result.stderr.strip("\n").split("\n")
        if len(lines) != 1 or not lines[0].startswith("nauplius: error: "):
            return f"not one error line: {arguments!r}: {result.stderr[:300]!r}"
        left = os.listdir(case_dir)
        if left:
            return f"files left after exit 2: {left}: {arguments!r}"
    return None


def test_generated_campaign_never_crashes_hangs_or_litters(tmp_path):
    cases = campaign()
    assert len(cases) >= 200
    with concurrent.futures.ThreadPoolExecutor(max_workers=2) as pool:
        problems = [p for p in pool.map(lambda c: check_case(c, str(tmp_path)), cases) if p]
    assert not problems, f"{len(problems)} of {len(cases)} cases:\n" + "\n".join(problems[:20])


# --- regression tests for the audit's findings ---------------------------------------------

def test_plot_path_is_never_run_by_a_shell(tmp_path):
    result, _ = run(["shoot", "--case", "a", "--plot", "q';touch INJECTED;'.png"], tmp_path)
    assert result.returncode == 0, result.stderr
    assert not (tmp_path / "INJECTED").exists()
    assert (tmp_path / "q';touch INJECTED;'.png").stat().st_size > 1000
    result, _ = run(["shoot", "--case", "a", "--plot", "it's.png"], tmp_path)
    assert result.returncode == 0 and (tmp_path / "it's.png").exists()


@pytest.mark.parametrize("arguments,message", [
    (["brackets", "--at", "(" * 50000 + "1" + ")" * 50000 + ",0,0"], "nested too deeply"),
    (["shoot", "--case", "a", "--nodes", "2147483647"], "--nodes"),
    (["sweep", "--case", "a", "--vary", "x(T)", "--from", "0.1", "--to", "0.2",
      "--steps", "200000000"], "--steps"),
    (["shoot", "--bc", "phi(0)=0, phi(T)=1 0"], "space inside a number"),
    (["shoot", "--bc", "   "], "empty"),
    (["shoot", "--case", "a", "--T", ""], "--T"),
    (["flow", "--q0", "0,0,0,1,4", "--p0", "0,0,1,0,0", "--T", ""], "--T"),
    (["shoot", "--case", "a", "--max-seconds", "nan"], "--max-seconds"),
    (["shoot", "--case", "a", "--random-starts", "-5"], "--random-starts"),
    (["shoot", "--case", "a", "--json", ""], "--json"),
    (["shoot", "--case", "a", "--plot", "out.gif"], "--plot"),
    (["shoot", "--case", "a", "--guess", "/dev/zero"], "guess"),
    (["shoot", "--case", "a", "--guess", "/tmp"], "directory"),
])
def test_bad_input_is_one_line_and_exit_2_before_any_work(arguments, message, tmp_path):
    result, seconds = run(arguments, tmp_path)
    assert result.returncode == 2, result.stderr
    lines = result.stderr.strip().split("\n")
    assert len(lines) == 1 and message in lines[0], result.stderr
    assert seconds < 5.0  # rejected before the search (a search takes ~0.3 s or more)
    assert not os.listdir(tmp_path)


def test_analyze_rejects_files_that_are_not_shoot_results(tmp_path):
    # docs/cli.md "analyze": a missing file, a JSON without "bc"/"T", one without nodes, and
    # a negative horizon are bad input (exit 2, one line), before any integration.
    no_nodes = tmp_path / "no_nodes.json"
    no_nodes.write_text(json.dumps({"bc": "x(T)=0, y(T)=0.5", "T": 6.28, "q0": [0] * 5}))
    not_shoot = tmp_path / "other.json"
    not_shoot.write_text(json.dumps({"fields": {}}))
    for arguments, message in [(["analyze", str(tmp_path / "missing.json")], "missing.json"),
                               (["analyze", str(not_shoot)], "not a shoot JSON"),
                               (["analyze", str(no_nodes)], "nodes"),
                               (["analyze", SHOOT_JSON, "--conjugate-horizon", "-1"],
                                "--conjugate-horizon")]:
        result, _ = run(arguments, tmp_path)
        assert result.returncode == 2, (arguments, result.stderr)
        lines = result.stderr.strip().split("\n")
        assert len(lines) == 1 and message in lines[0], result.stderr


def test_analyze_refuses_a_start_that_disagrees_with_the_nodes(tmp_path):
    # A shoot JSON whose top-level q0 or p0 was changed (even to 1e308) no longer matches its
    # first node: bad input, one line naming the key, never analyzed from the nodes alone.
    with open(SHOOT_JSON) as f:
        document = json.load(f)
    for key, index, value in [("q0", 2, 1e308), ("p0", 0, document["p0"][0] + 1e-6)]:
        edited = json.loads(json.dumps(document))
        edited[key][index] = value
        path = tmp_path / f"edited_{key}.json"
        path.write_text(json.dumps(edited))
        result, _ = run(["analyze", str(path)], tmp_path)
        assert result.returncode == 2, result.stderr
        lines = result.stderr.strip().split("\n")
        assert len(lines) == 1 and f"'{key}' disagrees with the first node" in lines[0], lines
    result, _ = run(["analyze", SHOOT_JSON], tmp_path)  # the file as written
    assert result.returncode == 0, result.stderr


def test_analyze_of_a_shoot_json_names_its_verdict(tmp_path):
    result, _ = run(["analyze", SHOOT_JSON, "--json", "-"], tmp_path)
    assert result.returncode == 0, result.stderr
    doc = json.loads(result.stdout)
    assert doc["converged"] and doc["second_order"]["verdict"] in (
        "local_min", "not_min", "degenerate", "not_analyzed")
    assert doc["elastica_fit"]["fitted"]


def test_guess_with_wrong_length_p0_is_bad_input(tmp_path):
    guess = tmp_path / "guess.json"
    guess.write_text(json.dumps({"q0": [0, 0, 0, 1, 4], "p0": [1, 2, 3]}))
    result, _ = run(["shoot", "--case", "a", "--guess", str(guess)], tmp_path)
    assert result.returncode == 2 and "p0" in result.stderr, result.stderr
    assert len(result.stderr.strip().split("\n")) == 1


def test_csv_is_not_written_when_the_plot_extension_is_wrong(tmp_path):
    result, _ = run(["shoot", "--case", "a", "--csv", "t.csv", "--plot", "t.gif"], tmp_path)
    assert result.returncode == 2
    assert not (tmp_path / "t.csv").exists()


@pytest.mark.parametrize("arguments", [
    ["shoot", "--case", "a", "--starts", "100000", "--max-seconds", "1"],
    ["shoot", "--case", "a", "--random-starts", "100000", "--max-seconds", "1"],
    ["shoot", "--case", "a", "--nodes", "2000", "--max-seconds", "0.5"],
    ["shoot", "--bc", "x(T)=0.4, y(T)=2.0, stroke, phi(T)=phi(0)", "--max-seconds", "1"],
])
def test_deadline_is_hard_and_the_json_is_written(arguments, tmp_path):
    limit = float(arguments[-1])
    result, seconds = run([*arguments, "--json", "out.json"], tmp_path)
    assert result.returncode in (0, 1), result.stderr
    assert seconds < limit + 2.0, f"{seconds:.2f} s for a {limit} s deadline"
    document = json.loads((tmp_path / "out.json").read_text())
    assert "status" in document and "reason" in document


def test_json_is_written_when_nothing_converges(tmp_path):
    # A costate guess far from any extremal and one Levenberg-Marquardt iteration.
    (tmp_path / "guess.json").write_text('{"q0": [0, 0, 0, 1, 4], "p0": [5, -5, 5, -5, 5]}')
    result, _ = run(["shoot", "--case", "rotation", "--guess", "guess.json", "--max-iterations", "1",
                     "--json", "out.json"], tmp_path)
    assert result.returncode == 1
    document = json.loads((tmp_path / "out.json").read_text())
    assert document["converged"] is False and document["status"] == "not_converged"


def test_abnormal_flow_that_loses_its_constraints_exits_1(tmp_path):
    # A start off the annihilator of F1, F2, F3: by default it is projected onto it and the
    # constraints are kept (exit 0); with --no-project they are not, which is a failed
    # computation (exit 1, one line saying why), not a success with a note.
    arguments = ["abnormal", "flow", "--q0", "0,0,0,1,4", "--p0", "0.3,-0.2,0.5,0.1,0.7",
                 "--T", "20"]
    result, _ = run([*arguments, "--json", "-"], tmp_path)
    assert result.returncode == 0, result.stderr
    document = json.loads(result.stdout)
    assert document["constraints_kept"] and document["constraint_drift"] < 1e-8
    result, _ = run([*arguments, "--no-project"], tmp_path)
    assert result.returncode == 1
    assert "not kept" in result.stderr.strip().split("\n")[-1]


def test_many_threads_keep_stderr_to_one_line_per_message(tmp_path):
    result, _ = run(["shoot", "--case", "a", "--threads", "64", "--guess", "/nonexistent"],
                    tmp_path)
    assert result.returncode == 2
    assert len(result.stderr.strip().split("\n")) == 1
    result, _ = run(["shoot", "--case", "a", "--threads", "16"], tmp_path)
    assert result.returncode == 0
    assert result.stderr.strip() == "", result.stderr


# The second audit (docs/guarantees.md): each finding, on cases of the same kind.

def test_a_full_standard_output_is_a_failure():
    for arguments in (["brackets", "--at", "0,1,4"], ["paper"]):
        with open("/dev/full", "w") as full:
            result = subprocess.run([CLI, *arguments], stdout=full, stderr=subprocess.PIPE,
                                    text=True, timeout=60)
        assert result.returncode == 1, arguments
        assert "standard output" in result.stderr


def test_control_bytes_of_the_input_never_reach_the_terminal(tmp_path):
    result, _ = run(["shoot", "--bc", "x(T)=\x1b[31m1\x07"], tmp_path)
    assert result.returncode == 2
    assert "\x1b" not in result.stderr and "\x07" not in result.stderr
    assert "\\x1b" in result.stderr


@pytest.mark.parametrize("content, message", [
    ('\ufeff{"q0": [0, 0, 0, 1, 4]}', "needs 'q0' and 'p0'"),    # BOM, then JSON
    ("[1, 2, 3]", "must hold a JSON object"),
    ("  42\n", "must hold a JSON object"),
    ("DEEP", "nested deeper than 64 levels"),  # 2 MB of "[", made below (not in the test id)
])
def test_json_guesses_are_read_as_json(content, message, tmp_path):
    if content == "DEEP":
        content = "[" * 2_000_000
    (tmp_path / "guess.json").write_text(content, encoding="utf-8")
    result, seconds = run(["shoot", "--case", "a", "--guess", "guess.json"], tmp_path)
    assert result.returncode == 2 and message in result.stderr, result.stderr
    assert seconds < 5


def test_csv_guesses_with_a_bom_or_old_mac_line_endings(tmp_path):
    rows = "t,x,y,phi,theta1,theta2\r0,0,0,0,1,4\r"
    (tmp_path / "cr.csv").write_text(rows, encoding="utf-8", newline="")
    result, _ = run(["shoot", "--case", "a", "--guess", "cr.csv"], tmp_path)
    assert result.returncode == 2 and "at least 3 rows" in result.stderr, result.stderr
    (tmp_path / "bom.csv").write_text("\ufeff" + rows.replace("\r", "\n"), encoding="utf-8")
    result, _ = run(["shoot", "--case", "a", "--guess", "bom.csv"], tmp_path)
    assert "missing t" not in result.stderr, result.stderr


@pytest.mark.parametrize("bc", ["x(T)=1e308, y(T)=0, stroke", "x(T)=0, y(T)=-3e7",
                                "phi(0)=0, phi(T)=1e200"])
def test_huge_boundary_values_are_refused_up_front(bc, tmp_path):
    result, seconds = run(["shoot", "--bc", bc, "--json", "out.json"], tmp_path)
    assert result.returncode == 2 and "beyond the supported" in result.stderr, result.stderr
    assert seconds < 2 and not (tmp_path / "out.json").exists()


@pytest.mark.parametrize("bc", ["theta1(0)=1, theta1(T)=3e5", "x(T)=1e-290, y(T)=0, stroke",
                                "phi(0)=0, phi(T)=7e5"])
def test_deadlines_hold_where_flows_are_hard(bc, tmp_path):
    result, seconds = run(["shoot", "--bc", bc, "--max-seconds", "0.4", "--json", "out.json"],
                          tmp_path)
    assert result.returncode in (0, 1), result.stderr
    assert seconds < 0.4 + 1.0, f"{seconds:.2f} s"
    document = json.loads((tmp_path / "out.json").read_text())
    assert document["cut_short"] is True or document["status"] == "converged"


def test_a_deadline_during_a_guess_solve_says_stopped(tmp_path):
    first, _ = run(["shoot", "--case", "elastica", "--json", "elastica.json"], tmp_path)
    assert first.returncode == 0
    result, _ = run(["shoot", "--bc", "x(T)=0.1, y(T)=0.5, stroke", "--T", "8", "--guess",
                     "elastica.json", "--max-seconds", "0.02", "--json", "out.json"], tmp_path)
    document = json.loads((tmp_path / "out.json").read_text())
    assert document["status"] == "stopped" and document["cut_short"] is True
    assert "integration" not in document["reason"]


def test_a_multi_arc_guess_is_held_to_the_total_segment_limit(tmp_path):
    arcs = [{"kind": "interior", "t0": 0, "t1": 3, "segments": 1500},
            {"kind": "boundary", "face": "theta1=pi", "t0": 3, "t1": 6.283185307179586,
             "segments": 1500}]
    nodes = [[0.0] + [0.0] * 10 for _ in range(3001)]
    (tmp_path / "guess.json").write_text(json.dumps({"arcs": arcs, "nodes": nodes}))
    result, seconds = run(["shoot", "--case", "rotation", "--guess", "guess.json"], tmp_path)
    assert result.returncode == 2 and "more than 2000" in result.stderr, result.stderr
    assert seconds < 5


def test_an_interrupt_after_a_converged_extremal_keeps_it(tmp_path):
    # docs/cli.md: SIGINT stops the run, which still writes its JSON with the best verified
    # extremal so far (cut short) and exits 130; nothing from Ceres reaches stderr. 300 random
    # costate starts keep the search busy long after its first extremal.
    import signal
    process = subprocess.Popen(
        [CLI, "shoot", "--bc", "x(T)=0.1, y(T)=0.5, stroke", "--trace", "--random-starts", "300",
         "--json", "out.json"],
        cwd=tmp_path, stderr=subprocess.PIPE, text=True)
    lines = []
    for line in process.stderr:
        lines.append(line)
        if "-> converged" in line:
            break
    time.sleep(1.0)
    process.send_signal(signal.SIGINT)
    rest = process.communicate(timeout=30)[1]
    assert process.returncode == 130, rest
    document = json.loads((tmp_path / "out.json").read_text())
    assert document["status"] == "converged" and document["cut_short"] is True
    assert document["converged"] is True and "stopped: cancelled" in document["reason"]
    assert "WARNING" not in rest and "Terminating" not in rest


def test_figures_on_a_full_disk_are_whole_or_absent(tmp_path):
    # gnuplot exits 0 when the disk fills mid-image: the figure is checked (PNG IEND chunk)
    # before its rename. Small tmpfs mounts (root only; skipped elsewhere) fill at every stage.
    mount = tmp_path / "disk"
    mount.mkdir()
    seen_truncation_refused = False
    for kilobytes in range(420, 600, 20):
        if subprocess.run(["mount", "-t", "tmpfs", "-o", f"size={kilobytes}k", "tmpfs", str(mount)],
                          capture_output=True).returncode != 0:
            pytest.skip("needs permission to mount a tmpfs")
        try:
            result, _ = run(["shoot", "--case", "a", "--plot", "a.png"], mount)
            files = os.listdir(mount)
            if result.returncode == 0:
                data = (mount / "a.png").read_bytes()
                assert data[1:4] == b"PNG" and data[-8:-4] == b"IEND", kilobytes
            else:
                assert result.returncode == 1 and files == [], (kilobytes, files, result.stderr)
                assert ".tmp" not in result.stderr, result.stderr
                seen_truncation_refused |= "written whole" in result.stderr
        finally:
            subprocess.run(["umount", str(mount)], check=True)
    assert seen_truncation_refused


def dead_pid():
    """A process id that no longer exists (a child that has exited and been reaped)."""
    child = subprocess.run(["sh", "-c", "echo $$"], capture_output=True, text=True, check=True)
    return int(child.stdout)


def test_stale_temporary_files_of_killed_runs_are_removed(tmp_path):
    # SIGKILL leaves ".NAME.PID.N.tmp*" behind; the next run writing in that folder removes
    # those of processes that no longer exist, and keeps those of a live process (ours).
    stale = [tmp_path / f".out.json.{dead_pid()}.0.tmp", tmp_path / f".fig.png.{dead_pid()}.3.tmp.data"]
    alive = tmp_path / f".out.json.{os.getpid()}.0.tmp"
    other = tmp_path / ".notes.tmp"
    for path in [*stale, alive, other]:
        path.write_text("partial")
    result, _ = run(["shoot", "--case", "a", "--json", "r.json"], tmp_path)
    assert result.returncode == 0, result.stderr
    assert not any(path.exists() for path in stale)
    assert alive.exists() and other.exists()


def test_flow_samples_are_streamed_whole(tmp_path):
    # Every sample row reaches the CSV (N + 1 rows after the header), none on a failed run.
    arguments = ["flow", "--q0", "0,0,0,1,4", "--p0", "0.1,0.2,0.3,0.4,0.5"]
    result, _ = run([*arguments, "--csv", "f.csv", "--samples", "300000"], tmp_path)
    assert result.returncode == 0, result.stderr
    lines = (tmp_path / "f.csv").read_text().splitlines()
    assert len(lines) == 300002 and lines[0].startswith("t,x,y,phi")
    assert abs(float(lines[-1].split(",")[0]) - 2 * 3.141592653589793) < 1e-12
    failed, _ = run([*arguments, "--max-steps", "10", "--csv", "g.csv"], tmp_path)
    assert failed.returncode == 1 and not (tmp_path / "g.csv").exists()
    assert not [name for name in os.listdir(tmp_path) if ".tmp" in name]
