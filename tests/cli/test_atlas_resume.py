"""`nauplius atlas --out DIR` killed with SIGKILL in the middle and run again with the same
command gives the map of an uninterrupted run, value for value (docs/methods.md §M9,
"Resuming"); a torn last line in the log is dropped and its work redone."""
import csv
import os
import signal
import subprocess
import time

CLI = os.environ["NAUPLIUS_CLI"]
ARGS = ["atlas", "--bc", "x(T)=X, y(T)=Y, phi(0)=0, phi(T)=0, stroke",
        "--grid", "X=0.2:0.4:3, Y=-0.2:0.2:3", "--tile", "2", "--threads", "2"]


def energies(folder):
    with open(os.path.join(folder, "atlas.csv")) as f:
        return [(row["i"], row["j"], row["energy"], row["converged"]) for row in csv.DictReader(f)]


def log_lines(folder):
    try:
        with open(os.path.join(folder, "atlas.log"), "rb") as f:
            return f.read().count(b"\n")
    except FileNotFoundError:
        return 0


def test_killed_and_resumed_run_equals_an_uninterrupted_one(tmp_path):
    whole = tmp_path / "whole"
    done = subprocess.run([CLI, *ARGS, "--out", str(whole)], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr

    cut = tmp_path / "cut"
    process = subprocess.Popen([CLI, *ARGS, "--out", str(cut)], stdout=subprocess.DEVNULL,
                               stderr=subprocess.DEVNULL)
    deadline = time.monotonic() + 300
    while log_lines(cut) < 3 and process.poll() is None and time.monotonic() < deadline:
        time.sleep(0.05)  # the settings line and two tiles
    assert process.poll() is None, "the run ended before it could be killed"
    process.send_signal(signal.SIGKILL)
    process.wait()
    assert not (cut / "atlas.csv").exists()  # outputs are written only at the end
    with open(cut / "atlas.log", "ab") as f:
        f.write(b'{"kind": "tile", "index": 3, "sites": [{"site"')  # a torn line

    again = subprocess.run([CLI, *ARGS, "--out", str(cut), "--json", "-"], capture_output=True,
                           text=True)
    assert again.returncode == 0, again.stderr
    assert '"dropped_records": 1' in again.stdout
    assert '"tiles_resumed": 0' not in again.stdout
    assert energies(cut) == energies(whole)
