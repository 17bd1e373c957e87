"""Randomized call sequences against the packed FMU binary (tools/fmu_fuzz/fmu_fuzz.c).

The C harness dlopens binaries/linux64/AnimalGaits.so of the extracted FMU and runs short random
sequences of fmi2 calls (all 34 functions; wrong states, NULL pointers, unknown value references,
special floats, hostile strings and resource URIs, a wrong GUID, many interleaved instances)
against an oracle of the FMI 2.0 Co-Simulation state machine. Its sequences run in child
processes, so a crash or a hang is reported with the seed that reproduces it; here the harness
itself runs in subprocesses with a timeout, in chunks spread over the cores.

Any violation fails the test: a crash, a hang, a non-finite Real output after an accepted
fmi2DoStep, or fmi2OK / fmi2Warning for a call that must be refused. The failure message lists
each class of violation with the first seed that shows it and its call trace; one seed replays
with `target/fmu_fuzz/fmu_fuzz target/fmu/AnimalGaits SEED 1 --trace`.

FUZZ_SEQUENCES (default 10,000) and FUZZ_FIRST_SEED (default 1) choose the seeds; `make fuzz` runs
200,000. Needs target/fmu/AnimalGaits.fmu (`make fmu`) and a C compiler (`make fuzz-harness`, which
this test runs). Missing: skipped locally, a failure when CI is set.
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field

import pytest

from animal_gaits_verify import paths
from conftest import missing_prerequisite

FUZZ_DIR = paths.REPO_ROOT / "target" / "fmu_fuzz"
HARNESS = FUZZ_DIR / "fmu_fuzz"
HARNESS_SANITIZED = FUZZ_DIR / "fmu_fuzz_sanitized"

SEQUENCES = int(os.environ.get("FUZZ_SEQUENCES", "10000"))
FIRST_SEED = int(os.environ.get("FUZZ_FIRST_SEED", "1"))
SANITIZED_SEQUENCES = 300
# Sequences per harness process: small enough to spread over the cores and to bound what one
# hung supervisor costs, large enough that process start-up (loading the FMU) does not matter.
CHUNK = 1000
# One sequence takes about 5 ms (an initialization with the stand gait 2-5 ms, with the default
# motion_matching 20-60 ms); the harness kills a sequence after its own --timeout. The chunk
# timeout only catches a harness that stopped supervising.
SEQUENCE_TIMEOUT_S = 60.0
CHUNK_TIMEOUT_S = 600.0

# The 34 functions as the harness names them in its summary (without the "fmi2" prefix).
FMI2_FUNCTIONS = (
    "GetTypesPlatform GetVersion SetDebugLogging Instantiate FreeInstance SetupExperiment "
    "EnterInitializationMode ExitInitializationMode Terminate Reset GetReal GetInteger GetBoolean "
    "GetString SetReal SetInteger SetBoolean SetString GetFMUstate SetFMUstate FreeFMUstate "
    "SerializedFMUstateSize SerializeFMUstate DeSerializeFMUstate GetDirectionalDerivative "
    "SetRealInputDerivatives GetRealOutputDerivatives DoStep CancelStep GetStatus GetRealStatus "
    "GetIntegerStatus GetBooleanStatus GetStringStatus"
).split()

SUMMARY = re.compile(r"^fmu_fuzz: (\d+) sequences .*?(\d+) accepted steps", re.M)
CALLS = re.compile(r"(\w+) (\d+) \((\d+)/(\d+)\)")
CLASS = re.compile(r"^  class \d+: (\d+) x, first seed (-?\d+): (.*)$", re.M)
VIOLATION_BLOCK = re.compile(r"^VIOLATION seed=.*?(?=^VIOLATION |^fmu_fuzz: |\Z)", re.M | re.S)


@dataclass
class FuzzRun:
    """The merged outcome of several harness processes."""

    sequences: int = 0
    accepted_steps: int = 0
    calls: dict[str, list[int]] = field(default_factory=dict)  # name -> [calls, accepted, refused]
    classes: dict[str, list[int]] = field(default_factory=dict)  # key -> [count, first seed]
    reports: list[str] = field(default_factory=list)  # first VIOLATION block of each class
    failures: list[str] = field(default_factory=list)  # harness processes that did not finish
    sanitizer_reports: list[str] = field(default_factory=list)  # stderr of runs with a sanitizer finding
    summaries: list[str] = field(default_factory=list)

    def add(self, label: str, returncode: int, out: str, err: str) -> None:
        summary = SUMMARY.search(out)
        if returncode not in (0, 1) or summary is None:
            how = f"killed by signal {-returncode}" if returncode < 0 else f"exit status {returncode}"
            self.failures.append(f"{label}: {how}\n--- stdout (end)\n{out[-4000:]}\n--- stderr (end)\n{err[-4000:]}")
            return
        self.sequences += int(summary.group(1))
        self.accepted_steps += int(summary.group(2))
        self.summaries.append(out[summary.start():].splitlines()[0])
        calls_line = next(line for line in out.splitlines() if line.startswith("fmu_fuzz: calls per function"))
        for name, n, accepted, refused in CALLS.findall(calls_line):
            totals = self.calls.setdefault(name, [0, 0, 0])
            for k, v in enumerate((n, accepted, refused)):
                totals[k] += int(v)
        blocks = VIOLATION_BLOCK.findall(out)
        for count, seed, key in CLASS.findall(out):
            if key not in self.classes:
                self.classes[key] = [0, int(seed)]
                block = next((b for b in blocks if f": {key}\n" in b and "reproduce:" in b), "")
                # The start says what and how to reproduce; the end has the calls that led to it.
                self.reports.append(block if len(block) < 10000 else f"{block[:3000]}\n[...]\n{block[-7000:]}")
            self.classes[key][0] += int(count)
        if "Sanitizer" in err or "runtime error:" in err:  # a sanitizer's report goes to stderr
            self.sanitizer_reports.append(f"{label} stderr:\n{err[:8000]}")
        if returncode == 1 and not self.classes:
            self.failures.append(f"{label}: exit status 1 without a violation class\n{err[-4000:]}")

    def message(self) -> str:
        lines = [f"{sum(c for c, _ in self.classes.values())} violations in {len(self.classes)} classes "
                 f"over {self.sequences} sequences:"]
        lines += [f"  {count} x, first seed {seed}: {key}" for key, (count, seed) in self.classes.items()]
        lines += self.failures + self.sanitizer_reports
        lines += ["", "first report of each class:", *self.reports]
        return "\n".join(lines)


def build_harness() -> None:
    """`make fuzz-harness`: both builds, up to date with tools/fmu_fuzz/fmu_fuzz.c."""
    if shutil.which("make") is None or shutil.which(os.environ.get("CC", "cc")) is None:
        missing_prerequisite("make and a C compiler are needed to build tools/fmu_fuzz/fmu_fuzz.c")
    build = subprocess.run(["make", "--no-print-directory", "-s", "fuzz-harness"], cwd=paths.REPO_ROOT,
                           capture_output=True, text=True, timeout=300)
    assert build.returncode == 0, f"make fuzz-harness failed:\n{build.stdout}\n{build.stderr}"


@pytest.fixture(scope="module")
def harness():
    build_harness()
    return HARNESS


def run_chunks(binary, fmu_dir, first: int, count: int, workdir, jobs: int, chunk: int,
               env: dict[str, str] | None = None) -> FuzzRun:
    """Seeds [first, first + count) in chunks of `chunk`, `jobs` harness processes at a time, each
    with its own scratch folder as working directory (relative resource locations resolve there)."""
    starts = list(range(first, first + count, chunk))

    def one(start: int):
        n = min(chunk, first + count - start)
        cwd = workdir / f"seeds_{start}"
        cwd.mkdir(parents=True, exist_ok=True)
        command = [str(binary), str(fmu_dir), str(start), str(n), "--keep-going", "--timeout", str(SEQUENCE_TIMEOUT_S)]
        label = f"seeds {start}..{start + n - 1}"
        try:
            done = subprocess.run(command, cwd=cwd, capture_output=True, text=True, errors="replace",
                                  timeout=CHUNK_TIMEOUT_S, env={**os.environ, **(env or {})})
        except subprocess.TimeoutExpired as err:
            out = err.stdout.decode(errors="replace") if isinstance(err.stdout, bytes) else (err.stdout or "")
            return label, -9, out, f"the harness did not finish within {CHUNK_TIMEOUT_S} s"
        return label, done.returncode, done.stdout, done.stderr

    run = FuzzRun()
    with ThreadPoolExecutor(max_workers=jobs) as pool:
        for label, code, out, err in pool.map(one, starts):
            run.add(label, code, out, err)
    return run


def jobs() -> int:
    return max(1, min(2, os.cpu_count() or 1))


def test_random_call_sequences_find_no_violation(archive, harness, tmp_path):
    run = run_chunks(harness, archive.unzip_dir, FIRST_SEED, SEQUENCES, tmp_path, jobs(), CHUNK)
    print(f"\n{SEQUENCES} sequences from seed {FIRST_SEED}:", *run.summaries, sep="\n  ")
    assert not run.failures and not run.classes, run.message()
    assert run.sequences == SEQUENCES, run.message()
    # The oracle's checks are only as good as the calls that reach them: every function was called,
    # instances were initialized and stepped (so the finite-output check ran), and calls were
    # refused and accepted.
    assert sorted(run.calls) == sorted(FMI2_FUNCTIONS), sorted(set(FMI2_FUNCTIONS) ^ set(run.calls))
    never = [name for name, (n, _, _) in run.calls.items() if n == 0]
    assert not never, f"functions never called: {never}"
    assert run.calls["ExitInitializationMode"][1] > 0 and run.accepted_steps >= SEQUENCES // 10, run.summaries
    assert run.calls["DoStep"][2] > 0 and run.calls["SetReal"][2] > 0, run.calls


def test_the_harness_is_clean_under_address_and_undefined_behaviour_sanitizers(archive, harness, tmp_path):
    # The FMU (Rust) is not instrumented: this checks the harness's own memory use and the C
    # library calls the FMU makes (memcpy, strlen, ...), which the sanitizer intercepts. Leak
    # checking is off: the FMU's leaks are valgrind-fmu's job.
    run = run_chunks(HARNESS_SANITIZED, archive.unzip_dir, FIRST_SEED, SANITIZED_SEQUENCES, tmp_path, 1,
                     SANITIZED_SEQUENCES, env={"ASAN_OPTIONS": "detect_leaks=0:abort_on_error=0",
                                               "UBSAN_OPTIONS": "print_stacktrace=1"})
    print(f"\nsanitized build, {SANITIZED_SEQUENCES} sequences:", *run.summaries, sep="\n  ")
    # Violations of the oracle are the other test's to report; here only what the sanitizers see
    # (a report, and the child's death that follows it) counts.
    died = [key for key in run.classes if key.startswith(("crash:", "hang:"))]
    assert not run.failures and not run.sanitizer_reports and not died, run.message()
    assert run.sequences == SANITIZED_SEQUENCES, run.message()
