"""`mpirun -np 2 nauplius-atlas` against `nauplius atlas` (docs/cli.md "atlas"): the same map,
point by point and digit by digit, and the same files."""
import os
import subprocess

CLI = os.environ["NAUPLIUS_CLI"]
MPI_ATLAS = os.environ["NAUPLIUS_ATLAS_MPI"]
ARGS = ["--bc", "x(T)=X, y(T)=Y, phi(0)=0, phi(T)=0.3, stroke",
        "--grid", "X=0.1:0.4:4, Y=-0.2:0.2:3", "--tile", "2", "--threads", "1"]
MPIRUN = ["mpirun", "--allow-run-as-root", "--oversubscribe", "-np", "2"]


def test_two_ranks_give_the_one_process_map(tmp_path):
    one = subprocess.run([CLI, "atlas", *ARGS, "--out", str(tmp_path / "one")],
                         capture_output=True, text=True)
    assert one.returncode == 0, one.stderr
    two = subprocess.run([*MPIRUN, MPI_ATLAS, *ARGS, "--out", str(tmp_path / "two")],
                         capture_output=True, text=True)
    assert two.returncode == 0, two.stdout + two.stderr
    assert two.stdout.count("every point converged") == 1  # rank 0 reports, once
    with open(tmp_path / "one" / "atlas.csv") as a, open(tmp_path / "two" / "atlas.csv") as b:
        assert a.read() == b.read()
    # Bad input: one message (from rank 0), exit 2 from mpirun.
    bad = subprocess.run([*MPIRUN, MPI_ATLAS, "--bc", "x(T)=X, stroke", "--grid", "X=0:1:3"],
                         capture_output=True, text=True)
    assert bad.returncode == 2, bad.stdout + bad.stderr
    assert bad.stderr.count("nauplius-atlas:") == 1, bad.stderr
