"""The MuJoCo plant is built as specified and converts its state to the FMU's conventions.

No FMU needed: these check the plant alone (MjSpec from the URDF, actuators, friction, the crouched
start, and the frames of base.v (world) and base.w (body)).
"""

from __future__ import annotations

import tomllib

import numpy as np
import pytest

from animal_gaits_verify import paths
from animal_gaits_verify.conventions import PROJECT_JOINT_NAMES, quaternion_wxyz_to_rotation
from animal_gaits_verify.plants import UnknownPlantError, make_plant
from animal_gaits_verify.plants.mujoco import urdf_effort_limits
from animal_gaits_verify.urdf import read_urdf

H = 1.0 / 480.0


@pytest.fixture(scope="module", params=paths.ROBOT_NAMES)
def plant(request):
    return make_plant("mujoco", request.param, H)


def test_model_matches_the_urdf_and_toml(plant):
    urdf = paths.robot_urdf(plant.robot)
    config = tomllib.loads(urdf.with_suffix(".toml").read_text())
    m = plant.model
    assert m.opt.timestep == H
    # inertiafromgeom=false: the masses are the file's, none invented from collision geometry.
    assert plant.total_mass == pytest.approx(read_urdf(urdf).total_mass, rel=1e-12)
    efforts = urdf_effort_limits(urdf)
    for j, name in enumerate(PROJECT_JOINT_NAMES):
        act = m.actuator(f"{name}_motor")
        assert m.joint(int(act.trnid[0])).name == name
        assert tuple(act.ctrlrange) == (-efforts[name], efforts[name])
        assert act.gear[0] == 1.0
    mu = config["contact"]["friction_coefficient"]
    assert m.geom("floor").friction[0] == mu
    for g in plant._foot_geoms:
        assert m.geom_friction[g][0] == mu


def test_reset_is_crouched_at_rest_with_the_feet_touching(plant):
    plant.reset()
    s = plant.sensors()
    config = tomllib.loads(paths.robot_urdf(plant.robot).with_suffix(".toml").read_text())
    assert np.array_equal(s.q, config["stand"]["crouch_joint_angles"])
    assert np.array_equal(s.base_quat, [1, 0, 0, 0])
    assert np.all(s.qd == 0) and np.all(s.base_v == 0) and np.all(s.base_w == 0)
    feet = plant.foot_heights()
    assert np.min(feet) == pytest.approx(0.0, abs=1e-12)
    assert np.max(feet) < 1e-9, "all four feet touch (symmetric crouch)"


def test_joints_and_torques_are_mapped_by_name(plant):
    """A torque on one FMU joint index moves exactly that URDF joint's dof."""
    m, d = plant.model, plant.data
    for j in (0, 4, 11):
        plant.reset()
        tau = np.zeros(12)
        tau[j] = 1.0
        plant.apply_torques(tau)
        plant._mj.mj_forward(m, d)
        dof = int(m.joint(PROJECT_JOINT_NAMES[j]).dofadr[0])
        assert d.qfrc_actuator[dof] == pytest.approx(1.0)
        assert np.count_nonzero(d.qfrc_actuator) == 1


def test_base_velocity_is_world_and_angular_velocity_is_body(plant):
    """Free flight, trunk rolled and yawed: base.p moves along base.v (world axes), and the
    orientation turns about base.w expressed in the trunk's own axes."""
    m, d = plant.model, plant.data
    plant.reset()
    g = m.opt.gravity.copy()
    m.opt.gravity[:] = 0
    try:
        qf, vf = plant._qfree, plant._vfree
        half_yaw, half_roll = np.pi / 4, np.pi / 12  # yaw 90 deg, then roll 30 deg (body x)
        qz = np.array([np.cos(half_yaw), 0, 0, np.sin(half_yaw)])
        qx = np.array([np.cos(half_roll), np.sin(half_roll), 0, 0])
        w1, x1, y1, z1 = qz
        w2, x2, y2, z2 = qx
        quat = np.array([w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2, w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
                         w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2, w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2])
        d.qpos[qf:qf + 3] = [0, 0, 2.0]
        d.qpos[qf + 3:qf + 7] = quat
        d.qvel[:] = 0
        d.qvel[vf:vf + 3] = [1.0, 0, 0]
        d.qvel[vf + 3:vf + 6] = [0.5, 0, 0]
        plant._mj.mj_forward(m, d)
        before = plant.sensors()
        plant.step()
        after = plant.sensors()
        assert np.allclose(before.base_v, [1, 0, 0]) and np.allclose(before.base_w, [0.5, 0, 0])
        # Position: moved along WORLD x although the trunk's x axis points along world y.
        # (The legs' coupling changes the velocities by ~1e-8 in one step; the wrong frame would
        # be off by h = 2e-3.)
        assert np.allclose(after.base_p - before.base_p, [H, 0, 0], atol=1e-6)
        # Orientation: R_after = R_before Rx(0.5 h), a turn about the BODY x axis.
        R0, R1 = quaternion_wxyz_to_rotation(before.base_quat), quaternion_wxyz_to_rotation(after.base_quat)
        a = 0.5 * H
        Rx = np.array([[1, 0, 0], [0, np.cos(a), -np.sin(a)], [0, np.sin(a), np.cos(a)]])
        assert np.allclose(R1, R0 @ Rx, atol=1e-6)
        assert not np.allclose(R1, Rx @ R0, atol=1e-4), "the test must tell the two frames apart"
    finally:
        m.opt.gravity[:] = g
        plant.reset()


def test_unknown_plant():
    with pytest.raises(UnknownPlantError, match="available: mujoco"):
        make_plant("bullet", "a1", H)
