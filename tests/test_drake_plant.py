"""The Drake plant is built as specified and converts its state to the FMU's conventions.

The plant alone (no FMU) for every robot: time step, contact settings, friction, actuators and
effort limits from the URDF, the crouched start, and the sensor conversion checked independently
of the plant's own maps: against the MuJoCo plant for the same state (Sensors, foot positions and
foot velocities from each engine's own kinematics), against Drake's spatial velocity of the trunk
(base.w in BODY axes), and one free-flight step with the same torques in both plants. With the
FMU: Aliengo stands up in the Drake plant (4 s, ~3 s of wall time).
"""

from __future__ import annotations

import tomllib

import numpy as np
import pytest

from animal_gaits_verify import cosim, cosim_result, paths, tolerances
from animal_gaits_verify.conventions import LEGS, PROJECT_JOINT_NAMES, quaternion_wxyz_to_rotation
from animal_gaits_verify.plants import make_plant
from animal_gaits_verify.plants.mujoco import urdf_effort_limits

H = 1.0 / 480.0


@pytest.fixture(scope="module", params=paths.ROBOT_NAMES)
def plants(request):
    return make_plant("drake", request.param, H), make_plant("mujoco", request.param, H)


def random_state(rng, drake, height=1.0, w_max=0.5):
    """A state in the project's convention, joints inside the crouch +- 0.3 rad, in the air."""
    quat = rng.normal(size=4)
    quat /= np.linalg.norm(quat)
    q = np.concatenate([[0.1, -0.2, height], quat, drake.crouch + rng.uniform(-0.3, 0.3, 12)])
    v = np.concatenate([rng.uniform(-1, 1, 3), rng.uniform(-w_max, w_max, 3), rng.uniform(-2, 2, 12)])
    return q, v


def test_plant_is_configured_from_the_urdf_and_toml(plants):
    drake, _ = plants
    config = tomllib.loads(paths.robot_urdf(drake.robot).with_suffix(".toml").read_text())
    assert drake.plant.time_step() == H
    params = drake.contact_parameters()
    assert params["discrete_contact_approximation"] == "sap"
    assert params["contact_model"] == "point"
    mu = config["contact"]["friction_coefficient"]
    inspector = drake.diagram.GetSubsystemByName("scene_graph").model_inspector() \
        if drake.diagram.HasSubsystemNamed("scene_graph") else None
    assert inspector is not None
    from pydrake.geometry import Role

    frictions = {inspector.GetName(g): inspector.GetProximityProperties(g).GetProperty("material", "coulomb_friction")
                 for g in inspector.GetAllGeometryIds(Role.kProximity)}
    assert "floor" in {name.split("::")[-1] for name in frictions}
    for name, f in frictions.items():
        assert (f.static_friction(), f.dynamic_friction()) == (mu, mu), name
    efforts = urdf_effort_limits(paths.robot_urdf(drake.robot))
    assert np.array_equal(drake.effort_limits, [efforts[j] for j in PROJECT_JOINT_NAMES])
    assert drake.total_mass == pytest.approx(plants[1].total_mass, rel=1e-12)


def test_reset_is_crouched_at_rest_with_the_feet_touching(plants):
    drake, mujoco = plants
    drake.reset()
    mujoco.reset()
    s = drake.sensors()
    assert np.array_equal(s.q, drake.crouch)
    assert np.allclose(s.base_quat, [1, 0, 0, 0], atol=0)
    assert np.all(s.qd == 0) and np.all(s.base_v == 0) and np.all(s.base_w == 0)
    assert np.min(drake.foot_heights()) == pytest.approx(0.0, abs=1e-12)
    assert s.base_p[2] == pytest.approx(mujoco.sensors().base_p[2], abs=1e-12)
    assert drake.time == 0.0


def test_sensors_match_the_mujoco_plant_for_the_same_state(plants):
    drake, mujoco = plants
    rng = np.random.default_rng(7)
    for _ in range(5):
        q, v = random_state(rng, drake)
        drake.set_state(q, v)
        mujoco.set_state(q, v)
        sd, sm = drake.sensors(), mujoco.sensors()
        for field in ("base_p", "base_quat", "base_v", "base_w", "q", "qd"):
            assert np.max(np.abs(getattr(sd, field) - getattr(sm, field))) <= tolerances.PLANT_SENSORS_AGREE, field
        # Independent of both conversions: where the feet are and how fast they move, each from its
        # own engine's kinematics (MuJoCo's geom velocity; Drake's spatial velocity of the foot body).
        import mujoco as mj

        assert np.max(np.abs(drake.foot_positions() - mujoco.data.geom_xpos[mujoco._foot_geoms])) \
            <= tolerances.PLANT_FOOT_KINEMATICS_AGREE
        res = np.zeros(6)
        for i, leg in enumerate(LEGS):
            mj.mj_objectVelocity(mujoco.model, mujoco.data, mj.mjtObj.mjOBJ_GEOM, int(mujoco._foot_geoms[i]), res, 0)
            foot = drake.plant.GetBodyByName(f"{leg}_foot")
            v_drake = drake.plant.EvalBodySpatialVelocityInWorld(drake.plant_context, foot).translational()
            assert np.max(np.abs(v_drake - res[3:])) <= tolerances.PLANT_FOOT_KINEMATICS_AGREE, leg


def test_base_w_is_in_body_axes_and_base_v_in_world(plants):
    drake, _ = plants
    rng = np.random.default_rng(11)
    q, v = random_state(rng, drake)
    drake.set_state(q, v)
    s = drake.sensors()
    V = drake.plant.EvalBodySpatialVelocityInWorld(drake.plant_context, drake.trunk)
    R = quaternion_wxyz_to_rotation(s.base_quat)
    assert np.max(np.abs(s.base_w - R.T @ V.rotational())) <= tolerances.PLANT_SENSORS_AGREE
    assert np.max(np.abs(s.base_v - V.translational())) <= tolerances.PLANT_SENSORS_AGREE
    assert np.max(np.abs(s.base_w - v[3:6])) <= tolerances.PLANT_SENSORS_AGREE


def has_joint_friction(robot: str) -> bool:
    """Whether the URDF gives any joint <dynamics> friction or damping (the A1's: 0.2 N.m, 0.01)."""
    root = read_urdf_xml(paths.robot_urdf(robot))
    return any(float(d.get("friction", 0)) or float(d.get("damping", 0)) for d in root.iter("dynamics"))


def read_urdf_xml(path):
    import xml.etree.ElementTree as ET

    return ET.parse(path).getroot()


def test_base_quat_is_the_orientation_drake_uses(plants):
    """Drake's quaternion coordinates may drift off unit norm; Sensors report q / |q|, the rotation
    Drake uses for the trunk pose."""
    drake, _ = plants
    q, v = random_state(np.random.default_rng(5), drake)
    drake.set_state(q, v)
    layout = drake.layout
    positions = drake.plant.GetPositions(drake.plant_context)
    positions[layout.base_quaternion_q:layout.base_quaternion_q + 4] *= 1.01
    drake.plant.SetPositions(drake.plant_context, positions)
    s = drake.sensors()
    assert np.linalg.norm(s.base_quat) == pytest.approx(1.0, abs=1e-15)
    R = drake.plant.EvalBodyPoseInWorld(drake.plant_context, drake.trunk).rotation().matrix()
    assert np.max(np.abs(quaternion_wxyz_to_rotation(s.base_quat) - R)) <= tolerances.PLANT_SENSORS_AGREE


def test_one_free_flight_step_with_torques_matches_mujoco(plants):
    """Torques mapped by joint name: the same step in both engines, in the air. Only for robots
    without joint friction: MuJoCo turns the URDF's <dynamics friction> into frictionloss and
    Drake ignores it (the model difference the comparison report states), so for the A1 the step
    must differ, and this test checks that it does."""
    drake, mujoco = plants
    rng = np.random.default_rng(3)
    q, v = random_state(rng, drake)
    tau = rng.uniform(-0.5, 0.5, 12) * drake.effort_limits
    for p in (drake, mujoco):
        p.set_state(q, v)
        p.apply_torques(tau)
        p.step()
    sd, sm = drake.sensors(), mujoco.sensors()
    if has_joint_friction(drake.robot):
        assert np.max(np.abs(sd.qd - sm.qd)) > 100 * tolerances.PLANT_FREE_FLIGHT_STEP
        return
    for field in ("base_p", "base_quat", "base_v", "base_w", "q", "qd"):
        assert np.max(np.abs(getattr(sd, field) - getattr(sm, field))) <= tolerances.PLANT_FREE_FLIGHT_STEP, field
    # And the torque did something: without it the joint rates differ by far more than the bound.
    drake.set_state(q, v)
    drake.apply_torques(np.zeros(12))
    drake.step()
    assert np.max(np.abs(drake.sensors().qd - sm.qd)) > 100 * tolerances.PLANT_FREE_FLIGHT_STEP


def test_aliengo_stands_up_in_drake(archive):
    result = cosim.run_cosim("aliengo", "drake", 4.0, fmu_command_stand(), archive=archive)
    s = result.summary()
    assert result.failure is None, result.failure
    assert not s["fell"], s
    assert s["within_tolerance"], s
    hold = result.time >= result.rise_time + cosim_result.SETTLE_TIME
    assert np.allclose(result.column("plant.load_ratio")[hold], 1.0, atol=tolerances.DRAKE_STANDING_LOAD)


def fmu_command_stand():
    from animal_gaits_verify.fmu import Command

    return Command()
