#!/usr/bin/env python3
"""How nauplius's cost grows with the work (benchmarks/README.md, "scaling"): cold and warm times
against (i) the shooting nodes K, (ii) the horizon T, (iii) the target distance (energy ~1 to
~1000) and (iv) the global search's candidate starts. Medians of --runs runs of the CLI, with
where the time went (the JSON's search.direct_seconds, solve.seconds, integrations).

  python3 benchmarks/peers/scaling.py [--runs 3]
"""
import argparse
import json
import math
import os
import statistics
import subprocess
import sys
import tempfile
import time

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
NAUPLIUS = os.path.join(ROOT, "build", "cli", "nauplius")
BVP_PEER = os.path.join(ROOT, "benchmarks", "peers", "bvp_peer.py")


def shoot(args, workdir, runs):
    """Median wall time of `nauplius shoot ARGS` and the last run's JSON."""
    out = os.path.join(workdir, "s.json")
    times = []
    for _ in range(runs):
        started = time.perf_counter()
        done = subprocess.run([NAUPLIUS, "shoot", *args, "--json", out], capture_output=True,
                              text=True)
        times.append(time.perf_counter() - started)
        if done.returncode not in (0, 1):
            raise RuntimeError(f"nauplius shoot {' '.join(args)}: {done.stderr.strip()}")
    with open(out) as f:
        return statistics.median(times), json.load(f)


def line(label, seconds, doc):
    search = doc.get("search", {})
    solve = doc.get("solve", {})
    print(f"| {label} | {seconds:.3f} | {search.get('direct_seconds', float('nan')):.3f} | "
          f"{solve.get('seconds', float('nan')):.3f} | {solve.get('iterations', '')} | "
          f"{solve.get('integrations', '')} | {solve.get('segments', '')} | {doc['energy']:.9g} | "
          f"{doc['status']} |")
    sys.stdout.flush()


def header(title):
    print(f"\n### {title}\n")
    print("| run | wall s | direct s | shooting s | iterations | integrations | K | energy | status |")
    print("|---|---|---|---|---|---|---|---|---|")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=3)
    args = parser.parse_args()
    runs = args.runs
    print(f"# {time.strftime('%Y-%m-%d %H:%M')} on {os.uname().nodename}, {os.cpu_count()} cores;"
          f" medians of {runs} runs")
    with tempfile.TemporaryDirectory() as workdir:
        converged = os.path.join(workdir, "elastica.json")
        subprocess.run([NAUPLIUS, "shoot", "--case", "elastica", "--json", converged], check=True,
                       capture_output=True)
        guess = os.path.join(workdir, "guess.json")
        subprocess.run([sys.executable, BVP_PEER, "perturb", converged, guess], check=True)

        header("(i) shooting nodes K: the elastica warm (1e-3 guess, re-fitted onto K) and cold")
        for k in (10, 20, 40, 80):
            s, doc = shoot(["--case", "elastica", "--guess", guess, "--nodes", str(k),
                            "--no-second-order"], workdir, runs)
            line(f"warm K={k}", s, doc)
        for k in (10, 20, 40, 80):
            s, doc = shoot(["--case", "elastica", "--nodes", str(k), "--no-second-order"], workdir,
                           runs)
            line(f"cold K={k}", s, doc)

        header("(ii) horizon T, row (a)'s target: the same strokes slower, E·T constant")
        for factor in (1, 2, 4):
            s, doc = shoot(["--case", "a", "--T", f"{2 * factor}*pi", "--no-second-order"],
                           workdir, runs)
            line(f"T={2 * factor}pi (E*T={doc['energy'] * 2 * factor * math.pi:.6f})", s, doc)

        header("(iii) target distance: x(T) = y(T) = d, stroke")
        for d in (0.05, 0.1, 0.2, 0.4, 0.8, 1.0):
            s, doc = shoot(["--bc", f"x(T)={d}, y(T)={d}, stroke", "--no-second-order"], workdir,
                           runs)
            line(f"d={d}", s, doc)

        # A target where the search goes past tier 0 (on the elastica it stops after 16
        # candidates whatever --starts allows).
        hard = "x(T)=-0.3376, y(T)=0.7908, phi(T)=phi(0), stroke"
        header(f"(iv) candidate starts of the global search, {hard}")
        for starts in (16, 32, 64, 128):
            s, doc = shoot(["--bc", hard, "--starts", str(starts), "--no-second-order"],
                           workdir, runs)
            line(f"--starts {starts} ({doc['search']['starts']} solved)", s, doc)


if __name__ == "__main__":
    main()
