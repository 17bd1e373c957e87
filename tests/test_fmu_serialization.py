"""Serialized FMU states: a run saved at t and restored in a fresh instance of another process
continues bit for bit; blobs that are truncated, corrupted or of another version are refused.

Each side runs in its own Python process (the FMU binary loaded afresh), so nothing but the bytes
can carry the state across. Needs target/fmu/AnimalGaits.fmu (`make fmu`); missing: skipped
locally, a failure when CI is set.
"""

from __future__ import annotations

import json
import struct
import subprocess
import sys
import textwrap

import numpy as np
import pytest

from animal_gaits_verify import fmu as fmu_mod
from animal_gaits_verify.fmu_choices import repository_choices

OK, ERROR = 0, 3

# One side of the round trip: `mode` is "save" (run, serialize at the split, run on) or "restore"
# (deserialize into a fresh instance, run on). The inputs are a deterministic function of the step.
SIDE = textwrap.dedent(r'''
    import json, sys, tomllib
    import numpy as np
    from animal_gaits_verify import fmu as fmu_mod, paths

    mode, gait, blob_path, out_path, split, after = sys.argv[1:7]
    split, after = int(split), int(after)
    H = 1.0 / 480.0
    archive = fmu_mod.FmuArchive()
    cfg = tomllib.loads((paths.ROBOTS_DIR / "a1.toml").read_text())["stand"]
    q0 = np.array(cfg["joint_angles"])
    names = fmu_mod.INPUT_NAMES
    in_vrs = archive.vrs(names)
    real_out = archive.vrs(fmu_mod.REAL_OUTPUT_NAMES)
    int_out = archive.vrs(fmu_mod.INTEGER_OUTPUT_NAMES)

    def inputs(n):
        t = n * H
        phase = np.arange(12) * 0.7
        q = q0 + 0.03 * np.sin(2 * np.pi * 1.3 * t + phase)
        qd = 0.03 * 2 * np.pi * 1.3 * np.cos(2 * np.pi * 1.3 * t + phase)
        vx = min(0.4, 0.2 * t)
        return [vx, 0.0, 0.1] + [0.0, 0.0, cfg["base_height"]] + [1.0, 0.0, 0.0, 0.0] + [vx, 0.0, 0.0] \
            + [0.0, 0.0, 0.1] + list(q) + list(qd)

    def step(fmu, n):
        fmu.setReal(in_vrs, inputs(n))
        fmu.doStep(n * H, H)
        return [float(x).hex() for x in fmu.getReal(real_out)] + [str(x) for x in fmu.getInteger(int_out)]

    fmu = archive.instantiate()
    rows = []
    if mode == "save":
        fmu.setupExperiment(startTime=0.0)
        fmu.setString([archive.vr("gait")], [gait])
        fmu.setReal(archive.vrs(["stand.rise_time", "locomotion.start_delay"]), [0.3, 0.1])
        fmu.enterInitializationMode()
        fmu.exitInitializationMode()
        for n in range(split):
            step(fmu, n)
        state = fmu.getFMUstate()
        blob = fmu.serializeFMUstate(state)
        fmu.freeFMUstate(state)
        open(blob_path, "wb").write(bytes(blob))
    else:
        blob = open(blob_path, "rb").read()
        state = fmu.deSerializeFMUstate(blob)
        fmu.setFMUstate(state)
        fmu.freeFMUstate(state)
    for n in range(split, split + after):
        rows.append(step(fmu, n))
    fmu.terminate()
    fmu.freeInstance()
    json.dump(rows, open(out_path, "w"))
''')


def run_side(tmp_path, mode, gait, split, after):
    blob, out = tmp_path / f"{gait}.blob", tmp_path / f"{gait}-{mode}.json"
    proc = subprocess.run([sys.executable, "-c", SIDE, mode, gait, str(blob), str(out), str(split), str(after)],
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr[-3000:]
    return json.loads(out.read_text()), blob


@pytest.mark.parametrize("gait", repository_choices()["gait"])
def test_a_serialized_run_continues_bit_identically_in_another_process(archive, tmp_path, gait):
    # 0.3 s rise + 0.1 s delay, then walking; the split at 1.6 s falls between two MPC solves and
    # after the planner's first replans (every 0.5 s), 1 s after it takes every solver round.
    split, after = 768, 480
    saved, blob = run_side(tmp_path, "save", gait, split, after)
    restored, _ = run_side(tmp_path, "restore", gait, split, after)
    assert len(saved) == len(restored) == after
    diverged = [n for n, (a, b) in enumerate(zip(saved, restored)) if a != b]
    assert not diverged, f"first difference at step {split + diverged[0]}"
    # The run really walks: the torques move.
    tau = np.array([[float.fromhex(x) for x in row[:12]] for row in saved])
    assert np.ptp(tau, axis=0).max() > 0.5
    assert blob.stat().st_size > 1000


def fnv1a64(data: bytes) -> int:
    h = 0xCBF29CE484222325
    for b in data:
        h = ((h ^ b) * 0x100000001B3) & 0xFFFFFFFFFFFFFFFF
    return h


def reseal(body: bytes) -> bytes:
    """A blob with a valid length and checksum around `body` (header + payload, no checksum)."""
    body = body[:12] + struct.pack("<Q", len(body) + 8) + body[20:]
    return body + struct.pack("<Q", fnv1a64(body))


def deserialize_status(archive, blob: bytes) -> tuple[int, list[str]]:
    from ctypes import byref, c_char, c_void_p

    fmu = archive.instantiate()
    state = c_void_p()
    buf = (c_char * len(blob)).from_buffer_copy(blob) if blob else None
    try:
        status = fmu.fmi2DeSerializeFMUstate(fmu.component, buf, len(blob), byref(state))
    except Exception as err:  # fmpy raises for fmi2Error
        status = getattr(err, "status", ERROR)
    messages = [m.message for m in fmu_mod.log_of(fmu.instanceName)]
    fmu.freeInstance()
    return int(status or 0), messages


@pytest.fixture(scope="module")
def good_blob(archive):
    fmu = archive.instantiate()
    fmu.setupExperiment(startTime=0.0)
    fmu.setString([archive.vr("gait")], ["trot"])
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    for n in range(100):
        fmu.doStep(n / 480, 1 / 480)
    state = fmu.getFMUstate()
    blob = bytes(fmu.serializeFMUstate(state))
    fmu.freeFMUstate(state)
    fmu.freeInstance()
    return blob


def test_a_good_blob_deserializes(archive, good_blob):
    status, messages = deserialize_status(archive, good_blob)
    assert status == OK, messages


@pytest.mark.parametrize("damage", ["truncated", "half", "empty-header", "flipped-byte", "core-version",
                                    "fmu-version", "other-guid", "trailing"])
def test_a_bad_blob_is_refused_with_a_reason(archive, good_blob, damage):
    b = good_blob
    body = b[:-8]
    blob = {
        "truncated": b[:-1],
        "half": b[: len(b) // 2],
        "empty-header": b[:10],
        "flipped-byte": b[:200] + bytes([b[200] ^ 0x40]) + b[201:],
        "core-version": b[:8] + struct.pack("<I", 999) + b[12:],
        "fmu-version": reseal(body[:20] + struct.pack("<I", 999) + body[24:]),
        "other-guid": reseal(body.replace(archive.guid.encode(), archive.guid.encode().replace(b"8", b"9", 1))),
        "trailing": reseal(body + b"\0\0\0\0"),
    }[damage]
    status, messages = deserialize_status(archive, blob)
    assert status == ERROR
    reason = " ".join(messages)
    assert "fmi2DeSerializeFMUstate" in reason and "refused" in reason, reason
    expected = {"core-version": "version 999", "fmu-version": "version 999", "other-guid": "GUID",
                "flipped-byte": "checksum", "trailing": "after its last field"}.get(damage)
    if expected:
        assert expected in reason, reason
