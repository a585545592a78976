"""The peers of compare.sh give what they claim (ctest peers_answer_the_problem): Ipopt's
transcription of row (a) converges to the independent value of tests/data/reference/
extremals.json at second order in h, and solve_bvp's model reproduces the 25-digit fields of
brackets.json and, from the perturbed independent elastica, its energy."""
import json
import os
import subprocess
import sys

import pytest

PEER = os.environ["NAUPLIUS_IPOPT_PEER"]
HERE = os.path.dirname(os.path.abspath(__file__))
ROW_A = 3.8682558217035337       # extremals.json, "a"
ELASTICA = 45.12655331076872     # extremals.json, "elastica"


def ipopt(*args):
    done = subprocess.run([PEER, *args], capture_output=True, text=True, timeout=120)
    return done.returncode, done.stdout, done.stderr


@pytest.mark.parametrize("n", [100, 200])
def test_ipopt_peer_converges_to_row_a_at_second_order(n):
    status, out, _ = ipopt("--bc", "x(T)=0.1, y(T)=0.1, stroke", "--N", str(n))
    assert status == 0
    doc = json.loads(out)
    coarse_status, coarse_out, _ = ipopt("--bc", "x(T)=0.1, y(T)=0.1, stroke", "--N", str(n // 2))
    assert coarse_status == 0
    coarse = json.loads(coarse_out)
    error, coarse_error = abs(doc["energy"] - ROW_A), abs(coarse["energy"] - ROW_A)
    assert error < 3e-4 * ROW_A
    assert 2.5 < coarse_error / error < 6  # O(h²): halving h divides the error by ~4
    assert doc["endpoint_error"] < 1e-3 and doc["converged"]


def test_ipopt_peer_keeps_the_box():
    # Rotation by 2.5 > 2π/3: without the box the diagonal sweep, E = 9Δφ²/(4π) exactly (the
    # legs move at constant speed, which the trapezoidal rule integrates exactly); inside the
    # box it cannot fit, and the constrained optimum costs about four times as much (README:
    # 19.25 at Δφ = 2.513).
    closed_form = 9 * 2.5**2 / (4 * 3.141592653589793)
    status, out, _ = ipopt("--bc", "phi(0)=0, phi(T)=2.5", "--N", "60")
    free = json.loads(out)
    assert status == 0 and abs(free["energy"] - closed_form) < 1e-6 * closed_form
    status, out, _ = ipopt("--bc", "phi(0)=0, phi(T)=2.5", "--N", "60", "--box")
    boxed = json.loads(out)
    assert status in (0, 1) and 3 * closed_form < boxed["energy"] < 5 * closed_form


def test_ipopt_peer_sweep_matches_independent_cold_solves():
    # The warm-started sweep over x(T) ∈ [0.05, 0.1] (3 points) ends at row (a)'s target: each
    # energy equals a cold solve of that point by itself (the same transcription, the same local
    # minimum), and the last is row (a)'s value of extremals.json to the grid's O(h²) error.
    status, out, _ = ipopt("--bc", "x(T)=0.1, y(T)=0.1, stroke", "--N", "100", "--vary", "x(T)",
                           "--from", "0.05", "--to", "0.1", "--steps", "2")
    assert status == 0
    sweep = json.loads(out)
    assert sweep["points"] == 3 and sweep["converged"] == 3 and sweep["endpoint_error"] < 1e-3
    for value, energy in zip([0.05, 0.075, 0.1], sweep["energies"]):
        status, out, _ = ipopt("--bc", f"x(T)={value}, y(T)=0.1, stroke", "--N", "100")
        assert status == 0
        assert abs(json.loads(out)["energy"] - energy) < 1e-7 * energy
    assert abs(sweep["energies"][-1] - ROW_A) < 1e-3 * ROW_A
    status, _, err = ipopt("--bc", "x(T)=0.1, y(T)=0.1, stroke", "--vary", "y(0)", "--steps", "2")
    assert status == 2 and "no such equation" in err


def test_ipopt_peer_refuses_bad_input_in_one_line():
    for args in (["--N", "10"], ["--bc", "w(T)=1"], ["--bc", "x(T)=1", "--N", "1"],
                 ["--bc", "x(T)=1", "--what", "1"]):
        status, out, err = ipopt(*args)
        assert status == 2 and out == "" and err.count("\n") == 1 and "error" in err


def test_bvp_peer_model_and_elastica(tmp_path):
    pytest.importorskip("scipy", reason="scipy comes from benchmarks/peers/install.sh")
    bvp = os.path.join(HERE, "bvp_peer.py")
    assert subprocess.run([sys.executable, bvp, "check"]).returncode == 0
    with open(os.path.join(HERE, "..", "..", "tests", "data", "reference", "extremals.json")) as f:
        ref = json.load(f)
    elastica = next(e for e in ref["extremals"] if e["name"] == "elastica")
    nodes = elastica["nodes"]  # [t, z1..z10] rows
    saved, guess = tmp_path / "saved.json", tmp_path / "guess.json"
    saved.write_text(json.dumps({"bc": elastica["bc"], "nodes": nodes}))
    subprocess.run([sys.executable, bvp, "perturb", str(saved), str(guess)], check=True)
    done = subprocess.run([sys.executable, bvp, "solve", str(guess)], capture_output=True,
                          text=True, timeout=240)
    doc = json.loads(done.stdout)
    assert doc["status"] == "converged"
    assert abs(doc["energy"] - ELASTICA) < 1e-8 * ELASTICA
    assert doc["endpoint_error"] < 1e-8
