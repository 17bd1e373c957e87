"""The co-simulation loop against the loop before it was made fast, on the same run, interleaved.

    python -m animal_gaits_verify.bench_cosim [--robot aliengo] [--plant mujoco] [--duration 10] [--repeats 3]

The reference is the package as it was at REFERENCE_LOOP_COMMIT (fmpy's list-converting wrappers,
a dict of plant columns per step, the sensors built twice per step), checked out once into
target/bench/cosim-reference with `git worktree`. Each repeat runs the same closed-loop cell (the
robot walking at 0.5 m/s with the fixed trot, the same FMU file) first in a fresh process with the
reference package, then in one with this checkout's, so both see the same machine load. Each
process times, after its first run (imports, FMU extraction and plant build paid once):

- loop: plant steps per second of run_cosim's step loop, its share of a second run in the same
  process (the per-run startup: building the plant, instantiating and initialising the FMU);
- startup: the wall time of that second run minus its loop.

and writes the FMU outputs of its run (all but the two wall-clock solve times), which must be
identical to the last bit between the two loops (the speed-up may not change a single result). Prints a table and the ratios
(this loop / reference), and exits 1 if the outputs differ.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

from .paths import REPO_ROOT

# The last commit with the old loop (run_cosim before vectorized records and raw FMI calls).
REFERENCE_LOOP_COMMIT = "0b2481f700de3bb45bef6cc14e02a68139d0a73a"
REFERENCE_DIR = REPO_ROOT / "target" / "bench" / "cosim-reference"

# Run in a child process: times one warm-up run, then one timed run, with the package on sys.path.
_CHILD = r"""
import json, sys, time
import numpy as np
from animal_gaits_verify import cosim
from animal_gaits_verify.fmu import Command, FmuArchive

robot, plant, duration, fmu, out = sys.argv[1], sys.argv[2], float(sys.argv[3]), sys.argv[4], sys.argv[5]
archive = FmuArchive(fmu)
command = Command(0.5, 0.0, 0.0)
strings = {"gait": "trot"}
cosim.run_cosim(robot, plant, 1.0, command, archive=archive, strings=strings)  # warm-up

# Time the step loop: the first loop iteration starts after the FMU's initialization; tqdm's
# iterator is what run_cosim loops over, so wrapping it marks the loop's start and end.
import tqdm as tqdm_module
marks = {}
real_tqdm = tqdm_module.tqdm
def timed_tqdm(iterable, *args, **kwargs):
    def gen():
        marks["start"] = time.perf_counter()
        yield from iterable
        marks["end"] = time.perf_counter()
    return gen()
tqdm_module.tqdm = timed_tqdm
start = time.perf_counter()
result = cosim.run_cosim(robot, plant, duration, command, archive=archive, strings=strings)
wall = time.perf_counter() - start
archive.close()
steps = len(result.time)
loop = marks["end"] - marks["start"]
from animal_gaits_verify.fmu import OUTPUT_NAMES
# The two solve-time outputs are wall-clock measurements (report_solve_times), never reproducible.
kept = [k for k, name in enumerate(OUTPUT_NAMES) if not name.endswith(".solve_time")]
np.save(out, result.outputs[:, kept])
print(json.dumps({"steps": steps, "loop_s": loop, "startup_s": wall - loop}))
"""


def ensure_reference_checkout() -> Path:
    """target/bench/cosim-reference at REFERENCE_LOOP_COMMIT (made once with git worktree)."""
    marker = REFERENCE_DIR / "verification" / "animal_gaits_verify" / "cosim.py"
    if not marker.is_file():
        REFERENCE_DIR.parent.mkdir(parents=True, exist_ok=True)
        subprocess.run(["git", "-C", str(REPO_ROOT), "worktree", "prune"], check=True)
        subprocess.run(["git", "-C", str(REPO_ROOT), "worktree", "add", "--detach", "--force", str(REFERENCE_DIR),
                        REFERENCE_LOOP_COMMIT], check=True, capture_output=True)
    return REFERENCE_DIR / "verification"


def run_child(package_dir: Path, robot: str, plant: str, duration: float, fmu: Path, out: Path) -> dict:
    env = dict(os.environ, PYTHONPATH=str(package_dir))
    proc = subprocess.run([sys.executable, "-c", _CHILD, robot, plant, str(duration), str(fmu), str(out)],
                          env=env, capture_output=True, text=True, timeout=600)
    if proc.returncode != 0:
        raise RuntimeError(f"bench child ({package_dir}) failed:\n{proc.stderr[-2000:]}")
    return json.loads(proc.stdout.strip().splitlines()[-1])


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m animal_gaits_verify.bench_cosim", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--robot", default="aliengo")
    parser.add_argument("--plant", default="mujoco")
    parser.add_argument("--duration", type=float, default=10.0, help="simulated seconds of the timed run")
    parser.add_argument("--repeats", type=int, default=3, help="interleaved pairs of runs (default 3)")
    parser.add_argument("--fmu", default=str(REPO_ROOT / "target" / "fmu" / "AnimalGaits.fmu"))
    args = parser.parse_args(argv)
    fmu = Path(args.fmu).resolve()
    loops = {"reference": ensure_reference_checkout(), "this": REPO_ROOT / "verification"}
    figures: dict[str, list[dict]] = {name: [] for name in loops}
    identical = True
    with tempfile.TemporaryDirectory() as tmp:
        for repeat in range(args.repeats):
            outputs = {}
            for name, package in loops.items():
                out = Path(tmp) / f"{name}-{repeat}.npy"
                figures[name].append(run_child(package, args.robot, args.plant, args.duration, fmu, out))
                outputs[name] = np.load(out)
            same = outputs["reference"].shape == outputs["this"].shape and np.array_equal(
                outputs["reference"], outputs["this"], equal_nan=True)
            identical &= same
    print(f"co-simulation loop, {args.robot} on {args.plant}, trot at 0.5 m/s, {args.duration:g} s, "
          f"{args.repeats} interleaved repeats (median); load average {os.getloadavg()[0]:.2f}")
    print(f"{'loop':<12}{'steps/s':>10}{'startup (s)':>14}")
    medians = {}
    for name, rows in figures.items():
        rate = statistics.median(r["steps"] / r["loop_s"] for r in rows)
        startup = statistics.median(r["startup_s"] for r in rows)
        medians[name] = (rate, startup)
        print(f"{name:<12}{rate:>10.0f}{startup:>14.3f}")
    print(f"steps/s, this loop / reference: {medians['this'][0] / medians['reference'][0]:.2f}x; "
          f"startup per run after the first, this loop: {medians['this'][1]:.3f} s")
    print(f"FMU outputs identical to the last bit: {'yes' if identical else 'NO'}")
    return 0 if identical else 1


if __name__ == "__main__":
    sys.exit(main())
