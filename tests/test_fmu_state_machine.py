"""The FMU's state machine and its handling of bad input, through fmpy's FMU2Slave.

The allowed-call table below is written out again from the FMI 2.0.4 standard (section 4.2.4,
Co-Simulation), independently of the Rust table: every call that is NOT allowed in a state
must return fmi2Error, with a logged reason, and never crash. Calls with NULL pointers run in
a subprocess, so a crash there would be reported rather than take pytest down.

Needs target/fmu/AnimalGaits.fmu (`make fmu`). Missing: skipped locally, a failure when CI is set.
"""

from __future__ import annotations

import shutil
import subprocess
import sys
import textwrap
import tomllib
from ctypes import byref, c_char_p, c_double, c_int, c_uint, c_void_p

import numpy as np
import pytest

from animal_gaits_verify import fmu as fmu_mod
from conftest import fmi_status_of, fmu_messages

from animal_gaits_verify import paths

OK, WARNING, DISCARD, ERROR = 0, 1, 2, 3
H = 1.0 / 480.0


def crouch(robot: str = "a1") -> list[float]:
    return tomllib.loads((paths.ROBOTS_DIR / f"{robot}.toml").read_text())["stand"]["crouch_joint_angles"]


status_of = fmi_status_of
messages = fmu_messages


# ---- bringing an instance into each state ----------------------------------------------------------

def q_vrs(archive):
    return archive.vrs([f"q[{k}]" for k in range(1, 13)])


def tau_vrs(archive):
    return archive.vrs([f"tau[{k}]" for k in range(1, 13)])


def to_state(archive, state: str, robot: str = "a1", stop_time=None):
    fmu = archive.instantiate()
    if state == "instantiated":
        return fmu
    if state == "error":
        assert status_of(fmu.fmi2DoStep, fmu.component, 0.0, H, 1) == ERROR
        return fmu
    fmu.setupExperiment(startTime=0.0, stopTime=stop_time)
    fmu.setString([archive.vr("robot")], [robot])
    fmu.enterInitializationMode()
    if state == "initializationMode":
        return fmu
    fmu.setReal(q_vrs(archive), crouch(robot))
    fmu.exitInitializationMode()
    fmu.doStep(0.0, H)
    if state == "stepComplete":
        return fmu
    fmu.terminate()
    assert state == "terminated"
    return fmu


STATES = ("instantiated", "initializationMode", "stepComplete", "terminated", "error")
I, M, C, T, E = STATES
EVERYWHERE = set(STATES)

# Allowed states per call: the standard's table restricted to the states this FMU can reach
# (it never enters stepInProgress, stepFailed or stepCanceled).
ALLOWED = {
    "fmi2SetDebugLogging": EVERYWHERE,
    "fmi2SetupExperiment": {I},
    "fmi2EnterInitializationMode": {I},
    "fmi2ExitInitializationMode": {M},
    "fmi2Terminate": {C},
    "fmi2Reset": EVERYWHERE,
    "fmi2GetReal": {M, C, T, E},
    "fmi2GetInteger": {M, C, T, E},
    "fmi2GetBoolean": {M, C, T, E},
    "fmi2GetString": {M, C, T, E},
    "fmi2SetReal": {I, M, C},
    "fmi2SetInteger": {I, M, C},
    "fmi2SetBoolean": {I, M, C},
    "fmi2SetString": {I, M, C},
    "fmi2GetFMUstate": EVERYWHERE,
    "fmi2GetDirectionalDerivative": {M, C, T, E},
    "fmi2SetRealInputDerivatives": {I, M, C},
    "fmi2GetRealOutputDerivatives": {C, T, E},
    "fmi2DoStep": {C},
    "fmi2CancelStep": set(),
    "fmi2GetStatus": {C, T},
    "fmi2GetRealStatus": {C, T},
    "fmi2GetIntegerStatus": {C, T},
    "fmi2GetBooleanStatus": {C, T},
    "fmi2GetStringStatus": {C, T},
}


def call(archive, fmu, name: str) -> int:
    """Call `name` with arguments that are valid apart from the state (variables legal somewhere)."""
    c = fmu.component
    vr_tau = (c_uint * 1)(archive.vr("tau[1]"))
    vr_cmd = (c_uint * 1)(archive.vr("cmd.vx"))
    vr_robot = (c_uint * 1)(archive.vr("robot"))
    none = (c_uint * 1)()
    real, integer, boolean, string = (c_double * 1)(), (c_int * 1)(), (c_int * 1)(), (c_char_p * 1)()
    robot = (c_char_p * 1)(b"a1")
    args = {
        "fmi2SetDebugLogging": (c, 1, 0, None),
        "fmi2SetupExperiment": (c, 0, 0.0, 0.0, 0, 0.0),
        "fmi2EnterInitializationMode": (c,),
        "fmi2ExitInitializationMode": (c,),
        "fmi2Terminate": (c,),
        "fmi2Reset": (c,),
        "fmi2GetReal": (c, vr_tau, 1, real),
        "fmi2GetInteger": (c, none, 0, integer),
        "fmi2GetBoolean": (c, none, 0, boolean),
        "fmi2GetString": (c, vr_robot, 1, string),
        "fmi2SetReal": (c, vr_cmd, 1, (c_double * 1)(0.0)),
        "fmi2SetInteger": (c, none, 0, integer),
        "fmi2SetBoolean": (c, none, 0, boolean),
        "fmi2SetString": (c, vr_robot, 1, robot),
        "fmi2GetFMUstate": (c, byref(c_void_p())),
        "fmi2GetDirectionalDerivative": (c, vr_tau, 1, vr_cmd, 1, (c_double * 1)(1.0), real),
        "fmi2SetRealInputDerivatives": (c, vr_cmd, 1, (c_int * 1)(1), (c_double * 1)(0.0)),
        "fmi2GetRealOutputDerivatives": (c, vr_tau, 1, (c_int * 1)(1), real),
        "fmi2DoStep": (c, 1.0, H, 1),  # the time is checked after the state
        "fmi2CancelStep": (c,),
        "fmi2GetStatus": (c, 0, byref(c_int())),
        "fmi2GetRealStatus": (c, 2, byref(c_double())),
        "fmi2GetIntegerStatus": (c, 0, byref(c_int())),
        "fmi2GetBooleanStatus": (c, 3, byref(c_int())),
        "fmi2GetStringStatus": (c, 1, byref(c_char_p())),
    }[name]
    return status_of(getattr(fmu, name), *args)


ILLEGAL = [(state, name) for name, allowed in ALLOWED.items() for state in STATES if state not in allowed]


@pytest.mark.parametrize("state,name", ILLEGAL, ids=[f"{n}-in-{s}" for s, n in ILLEGAL])
def test_illegal_call_returns_error_with_a_reason(archive, state, name):
    fmu = to_state(archive, state)
    before = len(messages(fmu))
    assert call(archive, fmu, name) == ERROR
    logged = messages(fmu)[before:]
    assert any(m.startswith(f"{name}: illegal call sequence") for m in logged), logged
    # The instance is in the error state, and fmi2Reset brings it back.
    assert status_of(fmu.fmi2Reset, fmu.component) == OK
    fmu.freeInstance()


def test_every_function_of_the_table_is_exercised():
    assert len(ALLOWED) == 25  # + Instantiate, FreeInstance, GetTypesPlatform, GetVersion, Set/FreeFMUstate, serialization
    assert len(ILLEGAL) > 50


@pytest.mark.parametrize("state", [I, M, C])
def test_per_variable_rules_of_get_and_set(archive, state):
    """Fixed parameters can be set before and in init mode only, tunable ones also while stepping;
    inputs in every one of these states (in instantiated leniently: FMI 2.0 allows it from init
    mode on, and the value is kept); in init mode inputs and parameters can be read (leniently)."""
    fmu = to_state(archive, state)
    delay, bandwidth = archive.vr("locomotion.start_delay"), archive.vr("stand.bandwidth")
    vx, tau1 = archive.vr("cmd.vx"), archive.vr("tau[1]")
    set_delay = status_of(fmu.fmi2SetReal, fmu.component, (c_uint * 1)(delay), 1, (c_double * 1)(0.7))
    assert set_delay == (ERROR if state == C else OK)
    if state == C:
        assert any("locomotion.start_delay" in m and "fixed parameter" in m for m in messages(fmu)), messages(fmu)
    fmu.freeInstance()
    fmu = to_state(archive, state)
    assert status_of(fmu.fmi2SetReal, fmu.component, (c_uint * 1)(bandwidth), 1, (c_double * 1)(50.0)) == OK, "tunable"
    fmu.freeInstance()
    fmu = to_state(archive, state)
    set_vx = status_of(fmu.fmi2SetReal, fmu.component, (c_uint * 1)(vx), 1, (c_double * 1)(0.1))
    assert set_vx == OK
    warned = [m for m in messages(fmu) if "set in state Instantiated" in m]
    assert len(warned) == (1 if state == I else 0), messages(fmu)
    fmu.freeInstance()
    if state == M:
        fmu = to_state(archive, state)
        assert fmu.getInteger([archive.vr("mpc.status")]) == [-1], "not solved yet"
        fmu.setReal([vx], [0.25])
        assert fmu.getReal([vx]) == [0.25], "an input reads back as set"
        assert fmu.getReal([bandwidth]) == [35.6]
        assert sum("read in Initialization Mode" in m for m in messages(fmu)) == 1, "warned once"
        fmu.freeInstance()


def test_get_after_set_without_do_step_reads_the_last_outputs(archive):
    fmu = to_state(archive, C)
    tau = tau_vrs(archive)
    before = fmu.getReal(tau)
    fmu.setReal(q_vrs(archive), list(np.array(crouch()) + 0.1))
    assert fmu.getReal(tau) == before, "outputs are the last step's"
    assert fmu.getReal(q_vrs(archive)) == list(np.array(crouch()) + 0.1), "inputs the values just set"
    fmu.setReal(q_vrs(archive), crouch())
    fmu.getReal(tau)
    assert sum("after fmi2SetXXX without fmi2DoStep" in m for m in messages(fmu)) == 1, "warned once"
    fmu.freeInstance()


def test_an_input_set_when_instantiated_is_used(archive):
    """The first step's torques with q set in Instantiated equal those with q set in init mode."""
    q = list(np.array(crouch()) + 0.05)
    runs = []
    for set_early in (True, False):
        fmu = archive.instantiate()
        if set_early:
            fmu.setReal(q_vrs(archive), q)
        fmu.setupExperiment(startTime=0.0)
        fmu.enterInitializationMode()
        if not set_early:
            fmu.setReal(q_vrs(archive), q)
        fmu.exitInitializationMode()
        fmu.doStep(0.0, H)
        runs.append(fmu.getReal(tau_vrs(archive)))
        fmu.freeInstance()
    assert runs[0] == runs[1]
    fmu = archive.instantiate()
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    fmu.doStep(0.0, H)
    assert fmu.getReal(tau_vrs(archive)) != runs[0], "the default pose gives other torques"
    fmu.freeInstance()


def test_wrong_guid_fails_instantiate_with_a_logged_reason(archive):
    fmu = archive.slave(guid="{00000000-0000-0000-0000-000000000000}")
    with pytest.raises(Exception, match="Failed to instantiate"):
        fmu.instantiate(callbacks=fmu_mod.callbacks())
    logged = messages(fmu)
    assert any("wrong GUID" in m and archive.guid in m for m in logged), logged
    fmu.freeLibrary()


def test_model_exchange_is_refused(archive):
    fmu = archive.slave()
    c = fmu.fmi2Instantiate(fmu.instanceName.encode(), 0, archive.guid.encode(),
                            (archive.unzip_dir / "resources").as_uri().encode(), byref(fmu_mod.callbacks()), 0, 0)
    assert c is None
    assert any("Co-Simulation" in m for m in messages(fmu))
    fmu.freeLibrary()


def test_unknown_value_reference_is_an_error(archive):
    fmu = to_state(archive, C)
    assert status_of(fmu.fmi2GetReal, fmu.component, (c_uint * 1)(9999), 1, (c_double * 1)()) == ERROR
    assert any("unknown Real value reference 9999" in m for m in messages(fmu))
    fmu.reset()
    assert status_of(fmu.fmi2SetInteger, fmu.component, (c_uint * 1)(0), 1, (c_int * 1)(1)) == ERROR
    assert any("mpc.status (output) cannot be set" in m for m in messages(fmu))
    assert status_of(fmu.fmi2GetInteger, fmu.component, (c_uint * 1)(77), 1, (c_int * 1)()) == ERROR
    assert any("unknown Integer value reference 77" in m for m in messages(fmu))
    fmu.freeInstance()


@pytest.mark.parametrize("name,value", [("q[1]", float("nan")), ("cmd.vx", float("inf")), ("base.v[2]", -float("inf"))])
def test_nan_or_inf_input_is_rejected_then_reset_recovers(archive, name, value):
    fmu = to_state(archive, C)
    assert status_of(fmu.fmi2SetReal, fmu.component, (c_uint * 1)(archive.vr(name)), 1, (c_double * 1)(value)) == ERROR
    assert any(f"{name} = " in m and "not a finite number" in m for m in messages(fmu)), messages(fmu)
    assert status_of(fmu.fmi2DoStep, fmu.component, H, H, 1) == ERROR, "the instance is in the error state"
    fmu.reset()
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.setReal(q_vrs(archive), crouch())
    fmu.exitInitializationMode()
    for n in range(10):
        fmu.doStep(n * H, H)
    assert all(np.isfinite(fmu.getReal(tau_vrs(archive))))
    fmu.terminate()
    fmu.freeInstance()


def test_inputs_the_controller_rejects_are_logged(archive):
    """Finite but invalid inputs are rejected in fmi2DoStep by the controller, naming the input."""
    fmu = to_state(archive, C)
    fmu.setReal(archive.vrs(["base.quat[1]", "base.quat[2]"]), [1.0, 1.0])
    assert status_of(fmu.fmi2DoStep, fmu.component, H, H, 1) == ERROR
    assert any("base.quat" in m and "unit quaternion" in m for m in messages(fmu)), messages(fmu)
    fmu.freeInstance()
    fmu = to_state(archive, M)
    assert status_of(fmu.fmi2SetReal, fmu.component, (c_uint * 1)(archive.vr("stand.bandwidth")), 1,
                     (c_double * 1)(1e6)) == ERROR
    assert any("stand.bandwidth" in m and "outside its declared range" in m for m in messages(fmu))
    fmu.freeInstance()
    fmu = archive.instantiate()
    assert status_of(fmu.fmi2SetString, fmu.component, (c_uint * 1)(archive.vr("robot")), 1,
                     (c_char_p * 1)(b"spot")) == ERROR
    assert any('robot = "spot" rejected' in m and "aliengo" in m for m in messages(fmu)), messages(fmu)
    fmu.freeInstance()


def synthetic_run(archive, fmu, robot="a1", steps=200, stop_time=None, start=0, initialize=None) -> np.ndarray:
    """A deterministic open-loop input sequence (crouch + small waves); the torques of each step.

    Initializes the instance first if `initialize` (default: when starting at step 0)."""
    q0 = np.array(crouch(robot))
    qv, qdv, tv = q_vrs(archive), archive.vrs([f"qd[{k}]" for k in range(1, 13)]), tau_vrs(archive)
    if start == 0 if initialize is None else initialize:
        fmu.setupExperiment(startTime=0.0, stopTime=stop_time)
        fmu.setString([archive.vr("robot")], [robot])
        fmu.enterInitializationMode()
        fmu.setReal(qv, list(q0))
        fmu.exitInitializationMode()
    out = []
    for n in range(start, start + steps):
        t = n * H
        phase = np.arange(12) * 0.3
        fmu.setReal(qv, list(q0 + 0.05 * np.sin(2 * np.pi * t + phase)))
        fmu.setReal(qdv, list(0.05 * 2 * np.pi * np.cos(2 * np.pi * t + phase)))
        fmu.doStep(t, H)
        out.append(fmu.getReal(tv))
    return np.array(out)


def test_reset_gives_a_bit_identical_second_run(archive):
    fmu = archive.instantiate()
    first = synthetic_run(archive, fmu)
    fmu.terminate()
    fmu.reset()
    second = synthetic_run(archive, fmu)
    assert np.array_equal(first, second)
    assert np.max(np.abs(first)) > 1.0
    fmu.freeInstance()


def test_two_instances_in_one_process_stay_independent(archive):
    alone_a1 = synthetic_run(archive, a := archive.instantiate(), "a1")
    a.freeInstance()
    alone_laikago = synthetic_run(archive, b := archive.instantiate(), "laikago")
    b.freeInstance()

    a, b = archive.instantiate(), archive.instantiate()
    for fmu, robot in ((a, "a1"), (b, "laikago")):
        fmu.setupExperiment(startTime=0.0)
        fmu.setString([archive.vr("robot")], [robot])
        fmu.enterInitializationMode()
        fmu.setReal(q_vrs(archive), crouch(robot))
        fmu.exitInitializationMode()
    ra, rb = [], []
    for n in range(200):  # interleaved, and b's inputs are always different from a's
        ra.append(synthetic_run(archive, a, "a1", steps=1, start=n, initialize=False)[0])
        rb.append(synthetic_run(archive, b, "laikago", steps=1, start=n, initialize=False)[0])
    assert np.array_equal(np.array(ra), alone_a1)
    assert np.array_equal(np.array(rb), alone_laikago)
    # An error in one instance leaves the other untouched.
    assert status_of(a.fmi2DoStep, a.component, 0.0, H, 1) == ERROR
    rb_more = synthetic_run(archive, b, "laikago", steps=1, start=200)
    assert np.all(np.isfinite(rb_more))
    a.freeInstance()
    b.freeInstance()


def test_fmu_state_save_and_restore_repeats_bit_for_bit(archive):
    fmu = archive.instantiate()
    synthetic_run(archive, fmu, steps=100)
    state = fmu.getFMUstate()
    tail = synthetic_run(archive, fmu, steps=100, start=100)
    fmu.setFMUstate(state)
    again = synthetic_run(archive, fmu, steps=100, start=100)
    assert np.array_equal(tail, again)
    fmu.freeFMUstate(state)
    assert status_of(fmu.fmi2SetFMUstate, fmu.component, state) == ERROR, "a freed state is refused"
    fmu.reset()
    # Serialized and deserialized in the same instance, the state repeats the run as well
    # (across processes: test_fmu_serialization.py).
    saved = fmu.getFMUstate()
    fmu.setFMUstate(state_from := fmu.deSerializeFMUstate(fmu.serializeFMUstate(saved)))
    assert synthetic_run(archive, fmu, steps=10).shape == (10, 12)
    fmu.freeFMUstate(saved)
    fmu.freeFMUstate(state_from)
    fmu.freeInstance()


def test_stepping_past_the_stop_time_is_an_error(archive):
    fmu = archive.instantiate()
    stop = 10 * H
    synthetic_run(archive, fmu, steps=10, stop_time=stop)  # ends exactly at the stop time: fine
    assert status_of(fmu.fmi2DoStep, fmu.component, 10 * H, H, 1) == ERROR
    assert any("past stopTime" in m for m in messages(fmu)), messages(fmu)
    fmu.freeInstance()


def test_communication_point_must_follow_the_previous_step(archive):
    fmu = to_state(archive, C)  # time is now H
    assert status_of(fmu.fmi2DoStep, fmu.component, 5 * H, H, 1) == ERROR
    assert any("is not the FMU's current time" in m for m in messages(fmu))
    fmu.reset()
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.setReal(q_vrs(archive), crouch())
    fmu.exitInitializationMode()
    assert status_of(fmu.fmi2DoStep, fmu.component, 0.0, 0.0, 1) == ERROR, "h must be positive"
    fmu.freeInstance()


def test_status_functions(archive):
    fmu = to_state(archive, C)
    assert fmu.getRealStatus(2) == pytest.approx(H)            # fmi2LastSuccessfulTime
    assert fmu.getBooleanStatus(3) is False or fmu.getBooleanStatus(3) == 0  # fmi2Terminated
    assert status_of(fmu.fmi2GetStatus, fmu.component, 0, byref(c_int())) == DISCARD  # no async steps
    fmu.freeInstance()


def test_debug_logging_categories(archive):
    fmu = archive.instantiate()
    fmu.setDebugLogging(True, ["logEvents"])
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.setReal(q_vrs(archive), crouch())
    fmu.exitInitializationMode()
    events = [m for m in fmu_mod.log_of(fmu.instanceName) if m.category == "logEvents"]
    assert any("robot a1 loaded" in m.message for m in events)
    # An unknown category is ignored with a warning: the instance goes on.
    assert status_of(fmu.fmi2SetDebugLogging, fmu.component, 1, 1, (c_char_p * 1)(b"logNoSuchThing")) == WARNING
    assert any("unknown log category" in m and "ignored" in m for m in messages(fmu))
    fmu.doStep(0.0, H)
    fmu.freeInstance()


def run_with_resource_location(archive, unzip_dir, location: bytes | None):
    from fmpy.fmi2 import FMU2Slave

    fmu = FMU2Slave(guid=archive.guid, unzipDirectory=str(unzip_dir), modelIdentifier=archive.model_identifier,
                    instanceName=f"uri_{abs(hash(location))}")
    fmu_mod.log_of(fmu.instanceName).clear()
    c = fmu.fmi2Instantiate(fmu.instanceName.encode(), 1, archive.guid.encode(), location,
                            byref(fmu_mod.callbacks()), 0, 1)  # loggingOn: the FMU logs where its resources are
    return fmu, c


@pytest.mark.parametrize("form", ["file:///", "file:/", "file://localhost/", "percent-encoded", "NULL"])
def test_resource_location_forms(archive, tmp_path, form):
    # The percent-encoded form is tried on a folder whose name needs encoding.
    unzip = tmp_path / ("unpacked fmu, 100% é" if form == "percent-encoded" else "unpacked")
    shutil.copytree(archive.unzip_dir, unzip)
    resources = (unzip / "resources").resolve()
    location = {
        "file:///": f"file://{resources}".encode(),
        "file:/": f"file:{resources}".encode(),
        "file://localhost/": f"file://localhost{resources}".encode(),
        "percent-encoded": resources.as_uri().encode(),
        "NULL": None,  # the FMU then finds resources/ next to its binary
    }[form]
    fmu, c = run_with_resource_location(archive, unzip, location)
    assert c is not None, messages(fmu)
    fmu.component = c
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.setReal(q_vrs(archive), crouch())
    fmu.exitInitializationMode()
    fmu.doStep(0.0, H)
    assert any(str(resources) in m for m in messages(fmu)), messages(fmu)
    fmu.freeInstance()


def test_unsupported_resource_location_fails_instantiate(archive):
    fmu, c = run_with_resource_location(archive, archive.unzip_dir, b"http://example.org/resources")
    assert c is None
    assert any("only file: URIs" in m for m in messages(fmu))
    fmu.freeLibrary()


NULL_POINTER_SCRIPT = textwrap.dedent("""
    import sys
    import tomllib
    from ctypes import byref, c_char_p, c_uint, c_void_p
    from fmpy.fmi1 import FMICallException
    from animal_gaits_verify import fmu as fmu_mod, paths

    archive = fmu_mod.FmuArchive(sys.argv[1])

    def status(f, *args):
        try:
            r = f(*args)
            return 0 if r is None else int(r)
        except FMICallException as e:
            return e.status

    fmu = archive.instantiate("nulls")
    c = fmu.component
    in_step_complete = fmu.fmi2GetRealStatus  # needs stepComplete; reached below
    calls = {
        "GetReal(vr=NULL, nvr=3)": lambda: status(fmu.fmi2GetReal, c, None, 3, None),
        "SetReal(nvr=0, NULL)": lambda: status(fmu.fmi2SetReal, c, None, 0, None),
        "SetReal(value=NULL)": lambda: status(fmu.fmi2SetReal, c, (c_uint * 1)(52), 1, None),
        "SetString(value[0]=NULL)": lambda: status(fmu.fmi2SetString, c, (c_uint * 1)(0), 1, (c_char_p * 1)(None)),
        "SetDebugLogging(categories=NULL, n=2)": lambda: status(fmu.fmi2SetDebugLogging, c, 1, 2, None),
        "GetFMUstate(NULL)": lambda: status(fmu.fmi2GetFMUstate, c, None),
        "FreeFMUstate(NULL)": lambda: status(fmu.fmi2FreeFMUstate, c, None),
        "SetFMUstate(bogus)": lambda: status(fmu.fmi2SetFMUstate, c, c_void_p(12345678)),
        "DoStep(c=NULL)": lambda: status(fmu.fmi2DoStep, None, 0.0, 0.1, 1),
        "Reset(c=NULL)": lambda: status(fmu.fmi2Reset, None),
    }
    results = {}
    for name, f in calls.items():
        results[name] = f()
        assert status(fmu.fmi2Reset, c) == 0  # back to instantiated for the next one
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    crouch = tomllib.loads((paths.ROBOTS_DIR / "a1.toml").read_text())["stand"]["crouch_joint_angles"]
    fmu.setReal(archive.vrs([f"q[{k}]" for k in range(1, 13)]), crouch)
    fmu.exitInitializationMode()
    results["GetRealStatus(value=NULL)"] = status(in_step_complete, c, 2, None)
    fmu.fmi2FreeInstance(None)
    nameless = fmu.fmi2Instantiate(None, 1, archive.guid.encode(), None, byref(fmu_mod.callbacks()), 0, 0)
    no_callbacks = fmu.fmi2Instantiate(b"x", 1, None, None, None, 0, 0)
    fmu.freeInstance()
    archive.close()
    print(results, nameless, no_callbacks)
    expected_ok = {"SetReal(nvr=0, NULL)"}
    bad = {k: v for k, v in results.items() if v != (0 if k in expected_ok else 3)}
    sys.exit(1 if bad or nameless is not None or no_callbacks is not None else 0)
""")


def test_null_pointers_are_errors_not_crashes(archive):
    run = subprocess.run([sys.executable, "-c", NULL_POINTER_SCRIPT, str(archive.path)], capture_output=True,
                         text=True, timeout=120)
    assert run.returncode == 0, f"exit {run.returncode}\n{run.stdout}\n{run.stderr}"


def test_version_and_platform(archive):
    fmu = archive.slave()
    assert fmu.getVersion() == "2.0"
    assert fmu.getTypesPlatform() == "default"
    fmu.freeLibrary()
