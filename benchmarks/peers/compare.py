#!/usr/bin/env python3
"""nauplius against the tools a user would pick instead (benchmarks/peers/compare.sh runs this).

Every comparison runs the two programs alternately (A B A B ..., --runs each, as separate
processes: the time a user waits), and reports per problem: the median time of each, the median
of the pairwise ratios peer/nauplius, both energies and the accuracy of each:

* nauplius: its own re-verification at 100x tighter tolerances (the JSON's boundary residual,
  an integration of the extremal's state and costate from its nodes at rtol 1e-13: the
  largest jump at a node or BC residual);
* the Ipopt peer (ipopt_peer.cc): the leg path it returns re-integrated by the prescribed-stroke
  integrator at rtol 1e-12 (its BC residual there, and that path's exact energy);
* solve_bvp (bvp_peer.py): its own collocation residual and the BC residual of its solution
  re-integrated with scipy's DOP853 at rtol 1e-12.

|dE|/E is measured against the nauplius energy, re-verified at rtol 1e-13 and within 1e-10
of the independent values of tests/data/reference for row (a) and the elastica.
"""
import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
NAUPLIUS = os.path.join(ROOT, "build", "cli", "nauplius")
IPOPT_PEER = os.path.join(ROOT, "build", "benchmarks", "ipopt_peer")
BVP_PEER = os.path.join(ROOT, "benchmarks", "peers", "bvp_peer.py")

# name, nauplius case, BC text, box
COLD = [
    ("row (a)", "a", "x(T)=0.1, y(T)=0.1, stroke", False),
    ("elastica", "elastica", "x(T)=0.1, y(T)=0.5, phi(T)=phi(0), stroke", False),
    ("rotation, box", "rotation", "phi(0)=0, phi(T)=pi", True),
]


def timed(cmd, **kwargs):
    started = time.perf_counter()
    done = subprocess.run(cmd, capture_output=True, text=True, **kwargs)
    return time.perf_counter() - started, done


def run_nauplius(args, workdir):
    out = os.path.join(workdir, "n.json")
    seconds, done = timed([NAUPLIUS, "shoot", *args, "--json", out])
    if done.returncode != 0:
        raise RuntimeError(f"nauplius {' '.join(args)}: {done.stderr.strip()}")
    with open(out) as f:
        doc = json.load(f)
    v = doc["verification"]
    return seconds, {"energy": doc["energy"],
                     "error": max(v["boundary_residual"], v["continuity_residual"]),
                     "status": doc["status"]}


def run_ipopt(bc, intervals, box):
    cmd = [IPOPT_PEER, "--bc", bc, "--N", str(intervals)] + (["--box"] if box else [])
    seconds, done = timed(cmd)
    if done.returncode not in (0, 1):
        raise RuntimeError(f"ipopt_peer: {done.stderr.strip()}")
    doc = json.loads(done.stdout)
    return seconds, {"energy": doc["energy"], "error": doc["endpoint_error"],
                     "status": "converged" if doc["converged"] else f"status {doc['status']}"}


def alternate(a, b, runs):
    """Runs a() and b() alternately; returns their time lists and last results."""
    ta, tb, ra, rb = [], [], None, None
    for _ in range(runs):
        s, ra = a()
        ta.append(s)
        s, rb = b()
        tb.append(s)
    return ta, tb, ra, rb


def row(problem, peer, ta, tb, ra, rb, exact):
    ratios = [b / a for a, b in zip(ta, tb)]
    rel = lambda e: abs(e - exact) / abs(exact) if exact else float("nan")
    return {
        "problem": problem, "peer": peer,
        "nauplius_s": statistics.median(ta), "peer_s": statistics.median(tb),
        "ratio": statistics.median(ratios),
        "nauplius_E": ra["energy"], "peer_E": rb["energy"],
        "nauplius_err": ra["error"], "peer_err": rb["error"],
        "nauplius_dE": rel(ra["energy"]), "peer_dE": rel(rb["energy"]),
        "peer_status": rb["status"],
    }


def print_header():
    head = ("problem", "peer", "nauplius s", "peer s", "peer/nauplius", "E nauplius", "E peer",
            "endpoint err n / p", "|dE|/E n / p")
    print("| " + " | ".join(head) + " |")
    print("|" + "---|" * len(head))


def print_table(rows):
    for r in rows:
        print(f"| {r['problem']} | {r['peer']} | {r['nauplius_s']:.3f} | {r['peer_s']:.3f} | "
              f"{r['ratio']:.1f}x | {r['nauplius_E']:.9f} | {r['peer_E']:.9f} ({r['peer_status']}) | "
              f"{r['nauplius_err']:.1e} / {r['peer_err']:.1e} | "
              f"{r['nauplius_dE']:.1e} / {r['peer_dE']:.1e} |")
    sys.stdout.flush()


def cold_rows(args, workdir):
    rows = []
    for name, case, bc, box in COLD:
        for intervals in args.intervals:
            ta, tb, ra, rb = alternate(lambda: run_nauplius(["--case", case], workdir),
                                       lambda: run_ipopt(bc, intervals, box), args.runs)
            rows.append(row(f"{name}, cold", f"Ipopt N={intervals}", ta, tb, ra, rb, ra["energy"]))
            print_table(rows[-1:])
    return rows


def equal_accuracy_rows(args, workdir):
    """The N Ipopt needs to come within 1e-6 (relative) of the exact energy, and its time.
    Row (a) only: from its default guess Ipopt reaches another local minimum on the elastica
    (49.62 against 45.13, see the cold rows), and the rotation's N = 1000 already takes ~30 s."""
    rows = []
    for name, case, bc, box in COLD[:1]:
        _, exact = run_nauplius(["--case", case], workdir)
        intervals = 200
        while intervals <= args.max_intervals:
            _, r = run_ipopt(bc, intervals, box)
            if abs(r["energy"] - exact["energy"]) <= 1e-6 * abs(exact["energy"]):
                break
            intervals *= 2
        if intervals > args.max_intervals:
            print(f"| {name} | Ipopt not within 1e-6 up to N={args.max_intervals} |")
            continue
        ta, tb, ra, rb = alternate(lambda: run_nauplius(["--case", case], workdir),
                                   lambda: run_ipopt(bc, intervals, box), max(3, args.runs // 2))
        rows.append(row(f"{name}, equal accuracy", f"Ipopt N={intervals}", ta, tb, ra, rb,
                        exact["energy"]))
        print_table(rows[-1:])
    return rows


def warm_rows(args, workdir):
    """Elastica from a 1e-3-perturbed converged solution: nauplius --guess vs solve_bvp."""
    converged = os.path.join(workdir, "elastica.json")
    subprocess.run([NAUPLIUS, "shoot", "--case", "elastica", "--json", converged], check=True,
                   capture_output=True)
    guess = os.path.join(workdir, "guess.json")
    subprocess.run([sys.executable, BVP_PEER, "perturb", converged, guess, "--scale", "1e-3"],
                   check=True)

    def bvp():
        seconds, done = timed([sys.executable, BVP_PEER, "solve", guess])
        if done.returncode != 0:
            raise RuntimeError(f"bvp_peer: {done.stderr.strip()}")
        doc = json.loads(done.stdout)
        # The solver's own time: python's start-up and scipy's import are not solve_bvp's.
        return doc["seconds"], {"energy": doc["energy"], "error": doc["endpoint_error"],
                                "status": doc["status"]}

    def warm():
        # In-process solve time, like the peer's: the program's start-up is ~10 ms here.
        seconds, result = run_nauplius(["--case", "elastica", "--guess", guess,
                                        "--no-second-order"], workdir)
        with open(os.path.join(workdir, "n.json")) as f:
            return json.load(f)["solve"]["seconds"], result

    ta, tb, ra, rb = alternate(warm, bvp, args.runs)
    r = row("elastica, warm (1e-3 guess)", "scipy solve_bvp", ta, tb, ra, rb, ra["energy"])
    print_table([r])
    return [r]


SWEEP = ("row (a), x(T) from 0.1 to 0.3", "x(T)=0.1, y(T)=0.1, stroke", "x(T)", 0.1, 0.3)


def sweep_rows(args, workdir):
    """A 100-point sweep (nauplius sweep, wall time with its start-up) against 100 Ipopt
    solves at N = 200 in one process, each warm-started from the previous point's solution
    (the peer's own clock: its solves only). Energies compared point by point. Like for like,
    nauplius only follows the branch (--probe-every 0: the peer does not search either) and
    certifies nothing (--no-second-order: the peer has no second-order test); one run with its
    defaults (a global search and a verdict at every grid value) is timed after the table row."""
    name, bc, vary, lo, hi = SWEEP
    steps = args.sweep_points - 1
    out = os.path.join(workdir, "sweep.json")

    def ours(probe_every=0):
        like_for_like = ["--no-second-order"] if probe_every == 0 else []
        seconds, done = timed([NAUPLIUS, "sweep", "--bc", bc, "--vary", vary, "--from", str(lo),
                               "--to", str(hi), "--steps", str(steps), "--json", out,
                               "--probe-every", str(probe_every)] + like_for_like)
        if done.returncode != 0:
            raise RuntimeError(f"nauplius sweep: {done.stderr.strip()}")
        with open(out) as f:
            doc = json.load(f)
        grid = doc["grid"]
        return seconds, {"energies": [g["energy"] for g in grid],
                         "converged": sum(bool(g["converged"]) for g in grid),
                         "error": max(g["residual"] for g in grid)}

    def peer():
        _, done = timed([IPOPT_PEER, "--bc", bc, "--N", "200", "--vary", vary, "--from", str(lo),
                         "--to", str(hi), "--steps", str(steps)])
        if done.returncode not in (0, 1):
            raise RuntimeError(f"ipopt_peer: {done.stderr.strip()}")
        doc = json.loads(done.stdout)
        return doc["seconds"], {"energies": doc["energies"], "converged": doc["converged"],
                                "error": doc["endpoint_error"]}

    ta, tb, ra, rb = alternate(ours, peer, args.runs)
    worst = max(abs(b - a) / abs(a) for a, b in zip(ra["energies"], rb["energies"]))
    ratios = [b / a for a, b in zip(ta, tb)]
    print(f"| {name}, {steps + 1} points | Ipopt N=200, warm, {steps + 1} solves | "
          f"{statistics.median(ta):.3f} | {statistics.median(tb):.3f} | "
          f"{statistics.median(ratios):.1f}x | converged {ra['converged']} | converged "
          f"{rb['converged']} | {ra['error']:.1e} / {rb['error']:.1e} | "
          f"max |dE|/E peer {worst:.1e} |")
    seconds, probed = ours(probe_every=1)
    print(f"(nauplius sweep with its defaults, --probe-every 1 and verdicts, one run: {seconds:.2f} s, "
          f"converged {probed['converged']})")
    sys.stdout.flush()


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=5, help="runs of each program (>= 5)")
    parser.add_argument("--intervals", type=int, nargs="+", default=[200, 1000])
    parser.add_argument("--max-intervals", type=int, default=6400)
    parser.add_argument("--only", choices=["cold", "accuracy", "warm", "sweep"], nargs="+",
                        default=["cold", "accuracy", "warm", "sweep"])
    parser.add_argument("--sweep-points", type=int, default=100,
                        help="grid points of the sweep comparison")
    args = parser.parse_args()
    for program in (NAUPLIUS, IPOPT_PEER):
        if not os.access(program, os.X_OK):
            sys.exit(f"compare: {program} is missing: run scripts/setup.sh first")
    print(f"# {time.strftime('%Y-%m-%d %H:%M')} on {os.uname().nodename}, {os.cpu_count()} cores;"
          f" medians of {args.runs} alternating runs")
    print_header()
    with tempfile.TemporaryDirectory() as workdir:
        if "cold" in args.only:
            cold_rows(args, workdir)
        if "accuracy" in args.only:
            equal_accuracy_rows(args, workdir)
        if "warm" in args.only:
            warm_rows(args, workdir)
        if "sweep" in args.only:
            sweep_rows(args, workdir)


if __name__ == "__main__":
    main()
