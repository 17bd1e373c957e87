"""Perturbations are applied as physics says, in the engines, and never reach the FMU as knowledge.

Each perturbation is measured from the engine itself, in both plants where the engine allows it:
a push's change of the COM velocity (zero gravity, in the air) against impulse / total mass; the
plant's total mass and trunk inertia against the payload and scales; the ground's normal and
heights by ray casts (MuJoCo mj_ray) and signed distances (Drake QueryObject); the rough field's
amplitude and wavelength from MuJoCo's own hfield data; the torque the engine applies (MuJoCo
qfrc_actuator, Drake's net actuation port); the friction in the contact model. The sensor model's
latency, noise and bias, the random command profile and the parser are checked on their own. Two
short closed loops with the FMU (A1, MuJoCo): a push and a 3 cm step, run to the end without an
FMU error (survival is not required).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from animal_gaits_verify import cosim, paths, terrain
from animal_gaits_verify.conventions import quaternion_multiply, quaternion_wxyz_to_rotation
from animal_gaits_verify.fmu import Command
from animal_gaits_verify.perturbations import (Latency, Payload, PerturbationError, Perturbations, Push, RandomCommands,
                                               Rough, SensorNoise, Slope, Step, load_perturbation_file,
                                               parse_perturbations)
from animal_gaits_verify.plants import PlantSetup, make_plant
from animal_gaits_verify.push_schedule import PushSchedule
from animal_gaits_verify.random_commands import command_ranges, random_command_knots, target_ranges
from animal_gaits_verify.scenarios import load_scenario
from animal_gaits_verify.sensor_model import SensorModel
from animal_gaits_verify.urdf import read_urdf

H = 1.0 / 480.0
ROBOT = "a1"
PLANT_KINDS = ("mujoco", "drake")


def yaw_quaternion(yaw: float) -> np.ndarray:
    return np.array([math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2)])


def com_velocity(plant) -> np.ndarray:
    """The whole robot's COM velocity (m/s, world), from the engine."""
    if plant.name == "mujoco":
        import mujoco

        mujoco.mj_subtreeVel(plant.model, plant.data)
        return plant.data.subtree_linvel[plant.trunk_body].copy()
    return plant.plant.CalcCenterOfMassTranslationalVelocityInWorld(plant.plant_context)


def com_position(plant) -> np.ndarray:
    if plant.name == "mujoco":
        return plant.data.subtree_com[plant.trunk_body].copy()
    return plant.plant.CalcCenterOfMassPositionInWorld(plant.plant_context)


# ---- pushes --------------------------------------------------------------------------------------

@pytest.mark.parametrize("kind", PLANT_KINDS)
def test_push_changes_the_com_velocity_by_impulse_over_total_mass(kind):
    """Zero gravity, 1 m in the air (no contact), trunk yawed 30 degrees: a 5 N.s push at 90 degrees
    (left of the heading) over 0.1 s changes the COM velocity by 5 / m along world 120 degrees."""
    plant = make_plant(kind, ROBOT, H, PlantSetup(zero_gravity=True, payloads=(Payload(1.0, (0.05, 0.0, 0.05)),)))
    q = np.concatenate([[0.0, 0.0, 1.0], yaw_quaternion(math.radians(30)), plant.crouch])
    plant.set_state(q, np.zeros(18))
    push = Push(start=0.01, direction=90.0, impulse=5.0, duration=0.1)
    schedule = PushSchedule((push,), walking_start=0.0, dt=H)
    before = com_velocity(plant)
    for n in range(int(0.2 / H)):
        plant.set_external_force(schedule.force_at(n, plant.sensors().base_quat))
        plant.step()
    if kind == "mujoco":
        assert plant.data.ncon == 0
    delta = com_velocity(plant) - before
    expected = 5.0 / plant.total_mass * np.array([math.cos(math.radians(120)), math.sin(math.radians(120)), 0.0])
    print(f"{kind}: measured dv {delta}, expected {expected} (m = {plant.total_mass:.3f} kg)")
    assert np.linalg.norm(delta - expected) <= 0.02 * np.linalg.norm(expected)


def test_push_schedule_gives_the_exact_impulse_in_whole_steps():
    schedule = PushSchedule((Push(start=1.0, direction=0.0, impulse=5.0, duration=0.1),), walking_start=2.0, dt=H)
    forces = np.array([schedule.force_at(n, np.array([1.0, 0, 0, 0])) for n in range(int(4.0 / H))])
    on = np.flatnonzero(forces[:, 0])
    assert on[0] == round(3.0 / H) and len(on) == round(0.1 / H) and np.all(np.diff(on) == 1)
    assert np.sum(forces[:, 0]) * H == pytest.approx(5.0, rel=1e-12)
    assert np.all(forces[:, 1:] == 0)


# ---- mass, inertia, motors, friction ----------------------------------------------------------------

@pytest.mark.parametrize("kind", PLANT_KINDS)
def test_payload_and_model_scales_change_the_plant_mass_and_inertia(kind):
    """Total mass +2 kg with a 2 kg payload, and the COM where a point mass at the offset puts it;
    trunk mass x1.5 adds half the URDF trunk link's mass; inertia x2 adds the trunk link's own
    rotational inertia (about its COM) once more. MuJoCo fuses jointless bodies (the payload, the
    URDF's fixed links) into the trunk body, so the changes are measured as differences."""
    nominal = make_plant(kind, ROBOT, H)
    offset = (0.1, -0.02, 0.05)
    loaded = make_plant(kind, ROBOT, H, PlantSetup(payloads=(Payload(2.0, offset),)))
    heavier = make_plant(kind, ROBOT, H, PlantSetup(trunk_mass_scale=1.5))
    stiffer = make_plant(kind, ROBOT, H, PlantSetup(trunk_inertia_scale=2.0))
    assert loaded.total_mass - nominal.total_mass == pytest.approx(2.0, abs=1e-12)
    # The payload sits where asked: the COM moves by m (p_trunk + offset - c_nominal) / M_loaded
    # (trunk level at reset, so trunk-frame offsets are world offsets).
    c_nominal = com_position(nominal)
    expected = c_nominal + 2.0 * (loaded.sensors().base_p + np.array(offset) - c_nominal) / loaded.total_mass
    assert np.allclose(com_position(loaded), expected, atol=1e-12)
    trunk_link = read_urdf(paths.robot_urdf(ROBOT)).link_masses["trunk"]
    m0, I0 = trunk_mass_and_central_inertia(nominal)
    m1, _ = trunk_mass_and_central_inertia(heavier)
    _, I2 = trunk_mass_and_central_inertia(stiffer)
    assert m1 - m0 == pytest.approx(0.5 * trunk_link, abs=1e-12)
    assert heavier.total_mass - nominal.total_mass == pytest.approx(0.5 * trunk_link, abs=1e-12)
    assert np.allclose(I2 - I0, urdf_trunk_central_inertia(), atol=1e-12)


def urdf_trunk_central_inertia() -> np.ndarray:
    """The URDF trunk link's <inertia> (kg m^2, about its COM, in its inertial frame: rpy 0 here)."""
    import xml.etree.ElementTree as ET

    link = next(l for l in ET.parse(paths.robot_urdf(ROBOT)).getroot().iter("link") if l.get("name") == "trunk")
    origin = link.find("inertial/origin")
    assert origin is None or not any(float(v) for v in (origin.get("rpy") or "0 0 0").split())
    i = {k: float(v) for k, v in link.find("inertial/inertia").attrib.items()}
    return np.array([[i["ixx"], i["ixy"], i["ixz"]], [i["ixy"], i["iyy"], i["iyz"]], [i["ixz"], i["iyz"], i["izz"]]])


def trunk_mass_and_central_inertia(plant) -> tuple[float, np.ndarray]:
    """The trunk body's mass (kg) and its rotational inertia about its COM (3x3 kg m^2, trunk
    frame), as the engine holds them."""
    if plant.name == "mujoco":
        m, b = plant.model, plant.trunk_body
        R = quaternion_wxyz_to_rotation(m.body_iquat[b])
        return float(m.body_mass[b]), R @ np.diag(m.body_inertia[b]) @ R.T
    M = plant.trunk.CalcSpatialInertiaInBodyFrame(plant.plant_context)
    return float(M.get_mass()), M.Shift(M.get_com()).CalcRotationalInertia().CopyToFullMatrix3()


def test_motor_strength_scales_the_torque_mujoco_applies():
    import mujoco

    plant = make_plant("mujoco", ROBOT, H, PlantSetup(motor_strength_scale=0.6))
    m, d = plant.model, plant.data
    limits = plant.effort_limits
    tau = np.linspace(-0.5, 0.5, 12) * limits
    tau[0] = 2.0 * limits[0]  # beyond the effort limit: clamped, then scaled
    plant.apply_torques(tau)
    mujoco.mj_forward(m, d)
    applied = d.qfrc_actuator[plant._vj]
    assert np.allclose(applied, 0.6 * np.clip(tau, -limits, limits), rtol=1e-12)
    assert applied[0] == pytest.approx(0.6 * limits[0])


def test_motor_strength_scales_the_torque_drake_applies():
    plant = make_plant("drake", ROBOT, H, PlantSetup(motor_strength_scale=1.4))
    limits = plant.effort_limits
    tau = np.linspace(-0.5, 0.5, 12) * limits
    tau[3] = -3.0 * limits[3]
    plant.apply_torques(tau)
    plant.step()  # the net actuation port reports what the last discrete step applied
    net = plant.plant.get_net_actuation_output_port().Eval(plant.plant_context)
    applied = net[plant._u_index]
    assert np.allclose(applied, 1.4 * np.clip(tau, -limits, limits), rtol=1e-12)
    assert applied[3] == pytest.approx(-1.4 * limits[3])


def test_friction_coefficient_is_the_one_mujoco_contacts_use():
    plant = make_plant("mujoco", ROBOT, H, PlantSetup(friction=0.4, terrain=Step(0.03, 0.5)))
    m, d = plant.model, plant.data
    for name in ("floor", "step"):
        assert m.geom(name).friction[0] == 0.4
    assert np.all(m.geom_friction[plant._foot_geoms, 0] == 0.4)
    for _ in range(20):
        plant.step()
    assert d.ncon > 0
    assert all(d.contact[i].friction[0] == 0.4 for i in range(d.ncon))


def test_friction_coefficient_is_on_every_drake_proximity_geometry():
    from pydrake.geometry import Role

    plant = make_plant("drake", ROBOT, H, PlantSetup(friction=0.4, terrain=Step(0.03, 0.5)))
    inspector = plant.diagram.GetSubsystemByName("scene_graph").model_inspector()
    ids = inspector.GetAllGeometryIds(Role.kProximity)
    names = {inspector.GetName(g).split("::")[-1] for g in ids}
    assert {"floor", "step"} <= names
    for g in ids:
        f = inspector.GetProximityProperties(g).GetProperty("material", "coulomb_friction")
        assert (f.static_friction(), f.dynamic_friction()) == (0.4, 0.4), inspector.GetName(g)


# ---- terrain ------------------------------------------------------------------------------------

def mujoco_ground(plant, x: float, y: float) -> tuple[float, np.ndarray]:
    """(ground height, surface normal) under (x, y), by a downward ray cast in MuJoCo."""
    import mujoco

    normal = np.zeros(3)
    geom = np.zeros(1, np.int32)
    top = 5.0
    dist = mujoco.mj_ray(plant.model, plant.data, np.array([x, y, top]), np.array([0.0, 0.0, -1.0]), None, 1,
                         plant.trunk_body, geom, normal)
    assert dist >= 0 and int(geom[0]) in plant._terrain_geoms
    return top - dist, normal


def drake_ground_distances(plant, point) -> dict[str, tuple[float, np.ndarray]]:
    """{terrain geometry name: (signed distance, gradient)} of a world point, from Drake's QueryObject."""
    query = plant.plant.get_geometry_query_input_port().Eval(plant.plant_context)
    inspector = query.inspector()
    world = plant.plant.world_body()
    terrain_ids = set(plant.plant.GetCollisionGeometriesForBody(world))
    out = {}
    for r in query.ComputeSignedDistanceToPoint(np.asarray(point, dtype=float), 10.0):
        if r.id_G in terrain_ids:
            out[inspector.GetName(r.id_G).split("::")[-1]] = (float(r.distance), np.array(r.grad_W).ravel())
    return out


SLOPE = Slope(degrees=8.0, direction=30.0)


def slope_height(x: float, y: float) -> float:
    a, d = math.radians(SLOPE.degrees), math.radians(SLOPE.direction)
    return math.tan(a) * (x * math.cos(d) + y * math.sin(d))


def test_slope_normal_and_heights_in_mujoco():
    plant = make_plant("mujoco", ROBOT, H, PlantSetup(terrain=SLOPE))
    expected = terrain.slope_normal(SLOPE)
    assert expected[2] == pytest.approx(math.cos(math.radians(8.0)))
    for x, y in ((0.0, 0.0), (1.0, 0.5), (-2.0, 1.0)):
        z, normal = mujoco_ground(plant, x, y)
        assert z == pytest.approx(slope_height(x, y), abs=1e-9)
        assert np.allclose(normal, expected, atol=1e-9)
    # Uphill is along 30 degrees: the ground at 1 m along it is tan(8 deg) higher.
    assert mujoco_ground(plant, math.cos(math.radians(30)), math.sin(math.radians(30)))[0] == \
        pytest.approx(math.tan(math.radians(8.0)), abs=1e-9)


def test_slope_normal_and_heights_in_drake():
    plant = make_plant("drake", ROBOT, H, PlantSetup(terrain=SLOPE))
    expected = terrain.slope_normal(SLOPE)
    for x, y in ((0.0, 0.0), (1.0, 0.5), (-2.0, 1.0)):
        distance, gradient = drake_ground_distances(plant, [x, y, slope_height(x, y) + 0.1])["floor"]
        assert distance == pytest.approx(0.1 * expected[2], abs=1e-9)  # vertical 0.1 m = 0.1 cos(a) along n
        assert np.allclose(gradient, expected, atol=1e-9)


@pytest.mark.parametrize("height", [0.03, -0.03])
def test_step_height_and_edge_in_mujoco(height):
    plant = make_plant("mujoco", ROBOT, H, PlantSetup(terrain=Step(height, 0.5)))
    before, after = mujoco_ground(plant, 0.49, 0.2)[0], mujoco_ground(plant, 0.51, -0.3)[0]
    assert after - before == pytest.approx(height, abs=1e-12)
    assert before == pytest.approx(0.0, abs=1e-12)  # the start level is z = 0 either way
    assert mujoco_ground(plant, 3.0, 1.0)[0] == pytest.approx(height, abs=1e-12)


@pytest.mark.parametrize("height", [0.03, -0.03])
def test_step_height_and_edge_in_drake(height):
    """Heights from the signed distance of points 0.2 m up, 0.2 m from the edge (so no edge is
    nearer); the edge from points 5 mm above the upper level: beyond the edge the nearest terrain
    point is straight below (gradient +z), 1 cm before it it is the edge (gradient tilted)."""
    plant = make_plant("drake", ROBOT, H, PlantSetup(terrain=Step(height, 0.5)))

    def nearest(point):
        return min(drake_ground_distances(plant, point).values(), key=lambda r: r[0])

    assert 0.2 - nearest([0.3, 0.2, 0.2])[0] == pytest.approx(0.0, abs=1e-12)
    assert 0.2 - nearest([0.7, -0.3, 0.2])[0] == pytest.approx(height, abs=1e-12)
    assert 0.2 - nearest([3.0, 1.0, 0.2])[0] == pytest.approx(height, abs=1e-12)
    upper, (before, after) = max(0.0, height), ((0.49, 0.51) if height > 0 else (0.51, 0.49))
    distance, gradient = nearest([after, 0.1, upper + 0.005])
    assert distance == pytest.approx(0.005, abs=1e-12) and np.allclose(gradient, [0, 0, 1], atol=1e-12)
    distance, gradient = nearest([before, 0.1, upper + 0.005])
    assert distance == pytest.approx(math.hypot(0.01, 0.005), abs=1e-9) and abs(gradient[0]) > 0.8


def test_rough_field_amplitude_and_wavelength_in_mujoco():
    rough = Rough(amplitude=0.012, wavelength=0.3, seed=4)
    plant = make_plant("mujoco", ROBOT, H, PlantSetup(terrain=rough))
    m = plant.model
    geom = m.geom("rough")
    nrow, ncol = int(m.hfield_nrow[0]), int(m.hfield_ncol[0])
    heights = geom.pos[2] + m.hfield_size[0][2] * m.hfield_data.reshape(nrow, ncol)
    assert np.max(np.abs(heights)) == pytest.approx(rough.amplitude, abs=1e-8)
    cell_x = 2 * m.hfield_size[0][0] / (ncol - 1)
    cell_y = 2 * m.hfield_size[0][1] / (nrow - 1)
    wavelength = dominant_wavelength(heights, cell_x, cell_y)
    print(f"rough: peak {np.max(np.abs(heights)):.5f} m, dominant wavelength {wavelength:.4f} m")
    assert wavelength == pytest.approx(rough.wavelength, rel=0.05)
    # The engine's surface between samples: ray casts agree with the analytic field within the
    # linear-interpolation error of 8 samples per wavelength (< 8 % of the amplitude).
    rng = np.random.default_rng(0)
    scale = rough.amplitude / np.max(np.abs(terrain.rough_shape(rough, *np.meshgrid(
        np.arange(-2.0, 10.0 + 1e-9, 0.0375), np.arange(-3.0, 3.0 + 1e-9, 0.0375)))))
    for x, y in rng.uniform([-1.5, -2.5], [9.5, 2.5], size=(20, 2)):
        z = mujoco_ground(plant, x, y)[0]
        assert abs(z - scale * terrain.rough_shape(rough, x, y)) <= 0.08 * rough.amplitude


def dominant_wavelength(heights: np.ndarray, cell_x: float, cell_y: float) -> float:
    """1 / the power-weighted mean radial spatial frequency of a Hann-windowed 2D spectrum."""
    window = np.outer(np.hanning(heights.shape[0]), np.hanning(heights.shape[1]))
    power = np.abs(np.fft.fft2((heights - heights.mean()) * window)) ** 2
    fy = np.fft.fftfreq(heights.shape[0], cell_y)
    fx = np.fft.fftfreq(heights.shape[1], cell_x)
    radial = np.hypot(*np.meshgrid(fx, fy))
    return 1.0 / float(np.sum(radial * power) / np.sum(power))


def test_rough_field_boxes_in_drake_are_the_sampled_field():
    rough = Rough(amplitude=0.01, wavelength=0.3, seed=1)
    plant = make_plant("drake", ROBOT, H, PlantSetup(terrain=rough))
    grid = plant.terrain.grid
    rng = np.random.default_rng(2)
    measured = []
    for i, j in zip(rng.integers(0, grid.heights.shape[0], 15), rng.integers(0, grid.heights.shape[1], 15)):
        x, y = grid.x0 + j * grid.cell, grid.y0 + i * grid.cell
        distances = drake_ground_distances(plant, [x, y, 0.2])
        measured.append(0.2 - distances[f"rough_{i}_{j}"][0])
        assert measured[-1] == pytest.approx(grid.heights[i, j], abs=1e-12)
    assert np.max(np.abs(grid.heights)) == pytest.approx(rough.amplitude, abs=1e-15)
    assert grid.cell == pytest.approx(rough.wavelength / terrain.DRAKE_SAMPLES_PER_WAVELENGTH)


@pytest.mark.parametrize("ground", [SLOPE, Step(-0.03, 0.1), Rough(0.01, 0.3, 0)], ids=["slope", "step_down", "rough"])
def test_reset_puts_the_lowest_foot_on_the_ground_in_mujoco(ground):
    """MuJoCo's collision detection: the start pose lowered by 2 mm penetrates the terrain by
    2 mm along the ground normal at the deepest foot contact, and only feet touch."""
    plant = make_plant("mujoco", ROBOT, H, PlantSetup(terrain=ground))
    q = np.concatenate([plant.sensors().base_p - [0.0, 0.0, 0.002], [1.0, 0.0, 0.0, 0.0], plant.crouch])
    plant.set_state(q, np.zeros(18))
    d = plant.data
    feet = set(int(g) for g in plant._foot_geoms)
    contacts = [d.contact[i] for i in range(d.ncon)]
    assert contacts and all(set(int(g) for g in c.geom) & feet for c in contacts)
    deepest = -min(float(c.dist) for c in contacts)
    normal_z = terrain.slope_normal(ground)[2] if isinstance(ground, Slope) else 1.0
    print(f"mujoco {ground}: lowered 2 mm, deepest penetration {deepest * 1000:.4f} mm")
    # Exact for planes and boxes; MuJoCo's hfield is triangles, the start uses bilinear samples.
    assert deepest == pytest.approx(0.002 * normal_z, abs=1e-4 if isinstance(ground, Rough) else 1e-9)


@pytest.mark.parametrize("ground", [SLOPE, Step(-0.03, 0.1), Rough(0.01, 0.3, 0)], ids=["slope", "step_down", "rough"])
def test_reset_puts_the_lowest_foot_on_the_ground_in_drake(ground):
    """Drake's signed distances between the foot spheres and every terrain geometry at the start
    pose: the nearest foot is at distance 0, none penetrates."""
    plant = make_plant("drake", ROBOT, H, PlantSetup(terrain=ground))
    query = plant.plant.get_geometry_query_input_port().Eval(plant.plant_context)
    feet = [g for leg in ("FR", "FL", "RR", "RL")
            for g in plant.plant.GetCollisionGeometriesForBody(plant.plant.GetBodyByName(f"{leg}_foot"))]
    terrain_ids = plant.plant.GetCollisionGeometriesForBody(plant.plant.world_body())
    distances = [query.ComputeSignedDistancePairClosestPoints(f, g).distance for f in feet for g in terrain_ids]
    print(f"drake {ground}: nearest foot {min(distances) * 1000:.6f} mm from the terrain")
    assert min(distances) == pytest.approx(0.0, abs=1e-9)


# ---- sensors --------------------------------------------------------------------------------------

def falling_robot_readings(n: int):
    plant = make_plant("mujoco", ROBOT, H)
    readings = []
    for _ in range(n):
        readings.append(plant.sensors())
        plant.step()
    return readings


def test_latency_delays_the_sensors_by_exactly_k_steps():
    readings = falling_robot_readings(40)
    model = SensorModel(latency=Latency(steps=3))
    seen = [model.observe(s) for s in readings]
    for n, s in enumerate(seen):
        source = readings[max(n - 3, 0)]
        for field in ("base_p", "base_quat", "base_v", "base_w", "q", "qd"):
            assert np.array_equal(getattr(s, field), getattr(source, field)), (n, field)
    assert not np.array_equal(seen[10].q, readings[10].q), "the readings must change for the test to tell"


def test_noise_has_the_stated_sigma_and_bias():
    noise = SensorNoise(gyro_sigma=0.02, gyro_bias=0.01, attitude_sigma=0.003, attitude_bias=-0.002,
                        velocity_sigma=0.05, velocity_bias=0.03, encoder_sigma=0.001, encoder_bias=0.0005,
                        joint_velocity_sigma=0.1)
    true = falling_robot_readings(1)[0]
    model = SensorModel(noise=noise, seed=7)
    n = 20000
    samples = [model.observe(true) for _ in range(n)]

    def check(name, errors, sigma, bias):
        errors = np.asarray(errors)
        std, mean = errors.std(axis=0), errors.mean(axis=0)
        print(f"{name}: std {std.min():.5g}..{std.max():.5g} (sigma {sigma}), mean {mean.min():.3g}..{mean.max():.3g} "
              f"(bias {bias})")
        assert np.all(np.abs(std / sigma - 1) <= 0.03), name
        assert np.all(np.abs(mean - bias) <= 4 * sigma / math.sqrt(n)), name

    check("gyro", [s.base_w - true.base_w for s in samples], noise.gyro_sigma, noise.gyro_bias)
    check("velocity", [s.base_v - true.base_v for s in samples], noise.velocity_sigma, noise.velocity_bias)
    check("encoder", [s.q - true.q for s in samples], noise.encoder_sigma, noise.encoder_bias)
    check("joint velocity", [s.qd - true.qd for s in samples], noise.joint_velocity_sigma, 0.0)
    conj = true.base_quat * np.array([1, -1, -1, -1])
    rotvecs = [quaternion_log(quaternion_multiply(conj, s.base_quat)) for s in samples]
    check("attitude", rotvecs, noise.attitude_sigma, noise.attitude_bias)
    assert np.array_equal(samples[0].base_p, true.base_p)
    # Seeded: the same seed gives the same sequence, another seed another one.
    again = SensorModel(noise=noise, seed=7)
    other = SensorModel(noise=noise, seed=8)
    assert np.array_equal(again.observe(true).q, samples[0].q)
    assert not np.array_equal(other.observe(true).q, samples[0].q)


def quaternion_log(quat: np.ndarray) -> np.ndarray:
    """The rotation vector (rad) of a unit (w, x, y, z) quaternion."""
    w, v = quat[0], quat[1:]
    s = np.linalg.norm(v)
    return np.zeros(3) if s == 0 else 2 * math.atan2(s, w) * v / s


# ---- random commands ------------------------------------------------------------------------------

RANGES = np.array([[-1.0, 1.5], [-0.5, 0.5], [-1.0, 1.0]])


def test_random_commands_are_seeded_in_range_spaced_and_ramped():
    spec = RandomCommands(interval=(3.0, 8.0), ramp=1.0)
    knots = random_command_knots(spec, RANGES, walking_start=2.0, duration=200.0, seed=5)
    assert np.array_equal(knots, random_command_knots(spec, RANGES, 2.0, 200.0, 5))
    assert not np.array_equal(knots[:5], random_command_knots(spec, RANGES, 2.0, 200.0, 6)[:5])
    assert np.all(np.diff(knots[:, 0]) > 0)
    profile = cosim.CommandProfile.from_knots(knots)
    assert profile.at(0.0) == Command() and profile.at(1.99) == Command()
    # Knots after the first: pairs (change starts, previous target) -> (change ends, new target).
    starts, ends = knots[1::2], knots[2::2]
    assert np.allclose(ends[:, 0] - starts[:len(ends), 0], 1.0)
    assert starts[0, 0] == 2.0
    spacing = np.diff(starts[:, 0])
    assert np.all((spacing >= 3.0) & (spacing <= 8.0)) and spacing.min() < 4.0 and spacing.max() > 7.0
    targets = ends[:, 1:]
    assert np.all((targets >= RANGES[:, 0]) & (targets <= RANGES[:, 1]))
    # Uniform over the ranges: the targets spread over most of each range.
    assert np.all(targets.min(axis=0) < RANGES[:, 0] + 0.2 * np.ptp(RANGES, axis=1))
    assert np.all(targets.max(axis=0) > RANGES[:, 1] - 0.2 * np.ptp(RANGES, axis=1))
    # Reached over the ramp: half-way through, half-way between the targets; held afterwards.
    mid = profile.at(starts[1, 0] + 0.5)
    assert np.allclose([mid.vx, mid.vy, mid.wz], 0.5 * (targets[0] + targets[1]))
    held = profile.at(starts[1, 0] + 2.0)
    assert np.allclose([held.vx, held.vy, held.wz], targets[1])
    assert knots[-1, 0] >= 200.0 - 8.0


def test_random_commands_take_the_fmus_declared_ranges(archive):
    ranges = command_ranges(archive)
    for row, name in zip(ranges, ("cmd.vx", "cmd.vy", "cmd.wz")):
        assert tuple(row) == (float(archive.variables[name].min), float(archive.variables[name].max))
    assert np.all(ranges[:, 0] < ranges[:, 1])


def test_random_commands_take_their_own_ranges_within_the_declared_ones(archive):
    declared = command_ranges(archive)
    spec = parse_perturbations([{"kind": "random_commands", "vx": [-0.3, 0.9], "wz": [-0.5, 0.5]}], "test").random_commands
    ranges = target_ranges(spec, declared)
    assert ranges.tolist() == [[-0.3, 0.9], declared[1].tolist(), [-0.5, 0.5]]
    targets = random_command_knots(spec, ranges, 2.0, 500.0, 3)[2::2, 1:]
    assert np.all((targets >= ranges[:, 0]) & (targets <= ranges[:, 1]))
    assert targets[:, 0].min() < -0.1 and targets[:, 0].max() > 0.7
    too_fast = parse_perturbations([{"kind": "random_commands", "vx": [0.0, 99.0]}], "test").random_commands
    with pytest.raises(ValueError, match="outside the FMU's declared cmd.vx range"):
        target_ranges(too_fast, declared)
    with pytest.raises(PerturbationError, match="min <= max"):
        parse_perturbations([{"kind": "random_commands", "vy": [0.2, -0.2]}], "test")


# ---- parsing --------------------------------------------------------------------------------------

BAD_TABLES = {
    "unknown_kind": ({"kind": "earthquake"}, "unknown kind 'earthquake'"),
    "no_kind": ({"impulse": 5.0}, "unknown kind None"),
    "unknown_key": ({"kind": "push", "force": 5.0}, "unknown key(s) force for kind 'push'"),
    "text_value": ({"kind": "push", "impulse": "big"}, "push.impulse must be a number"),
    "bool_value": ({"kind": "friction", "coefficient": True}, "friction.coefficient must be a number"),
    "not_finite": ({"kind": "push", "impulse": float("nan")}, "push.impulse must be finite"),
    "negative_mass": ({"kind": "payload", "mass": -1.0}, "payload.mass must be in (0, 100] kg"),
    "short_offset": ({"kind": "payload", "offset": [0.0, 0.1]}, "payload.offset must be a list of 3 numbers"),
    "float_steps": ({"kind": "latency", "steps": 2.5}, "latency.steps must be an integer"),
    "negative_sigma": ({"kind": "sensor_noise", "gyro_sigma": -0.1}, "sensor_noise.gyro_sigma must be >= 0"),
    "steep_slope": ({"kind": "slope", "degrees": 60.0}, "slope.degrees must be in (-45, 45)"),
    "zero_step": ({"kind": "step", "height": 0.0}, "step.height must be non-zero"),
    "ramp_too_long": ({"kind": "random_commands", "interval": [2.0, 5.0], "ramp": 3.0}, "random_commands.ramp"),
    "empty_data": ({"kind": "data"}, "data must be given at least one of mocap_dir, manifest"),
    "zero_scale": ({"kind": "model", "motor_strength_scale": 0.0}, "model.motor_strength_scale must be in (0, 10]"),
}


@pytest.mark.parametrize("case", sorted(BAD_TABLES))
def test_bad_tables_name_the_source_table_and_what_was_expected(case):
    table, expected = BAD_TABLES[case]
    with pytest.raises(PerturbationError) as err:
        parse_perturbations([{"kind": "push"}, table], "grid.toml")
    assert "grid.toml [[perturbation]] 2" in str(err.value)
    assert expected in str(err.value)


def test_a_second_terrain_or_friction_is_an_error_but_pushes_add_up():
    with pytest.raises(PerturbationError, match=r"a second terrain \(slope, step or rough\) perturbation"):
        parse_perturbations([{"kind": "slope"}, {"kind": "rough"}], "s.toml")
    with pytest.raises(PerturbationError, match="a second friction perturbation"):
        parse_perturbations([{"kind": "friction"}], "a.toml") + parse_perturbations([{"kind": "friction"}], "b.toml")
    p = parse_perturbations([{"kind": "push", "impulse": 2}, {"kind": "push", "start": 4.0}], "p.toml")
    assert p.pushes == (Push(impulse=2.0), Push(start=4.0)) and isinstance(p.pushes[0].impulse, float)


def test_scenario_and_perturbation_files_name_the_file(tmp_path):
    path = tmp_path / "bad_scenario.toml"
    path.write_text('duration = 5.0\nknots = [[0.0, 0.1, 0.0, 0.0]]\n\n[[perturbation]]\nkind = "push"\n'
                    'impulse = 5.0\n\n[[perturbation]]\nkind = "wind"\n')
    with pytest.raises(PerturbationError, match=rf"{path} \[\[perturbation\]\] 2: unknown kind 'wind'"):
        load_scenario(str(path))
    extra = tmp_path / "extra.toml"
    extra.write_text('speed = 3\n')
    with pytest.raises(PerturbationError, match=rf"{extra}: unknown key\(s\) speed"):
        load_perturbation_file(extra)
    extra.write_text('[[perturbation]]\nkind = "latency"\nsteps = -1\n')
    with pytest.raises(PerturbationError, match=rf"{extra} \[\[perturbation\]\] 1: latency.steps"):
        load_perturbation_file(extra)


def test_cli_rejects_a_bad_perturbation_file_with_exit_status_2(tmp_path, capsys):
    path = tmp_path / "bad.toml"
    path.write_text('[[perturbation]]\nkind = "push"\nimpulse = "x"\n')
    assert cosim.main(["--perturbation", str(path)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("gaits-cosim: error: ") and str(path) in err[0]


def test_shipped_push_scenario_is_the_documented_lateral_push():
    scenario = load_scenario("push_walk")
    assert scenario.perturbations.pushes == (Push(start=2.0, direction=90.0, impulse=5.0, duration=0.1),)
    assert np.allclose(scenario.knots[:, 1:], [[0.5, 0.0, 0.0]])


# ---- closed loop with the FMU ---------------------------------------------------------------------

def test_closed_loop_with_a_push_runs_to_the_end(archive):
    push = Push(start=0.5, direction=90.0, impulse=5.0, duration=0.1)
    perturbations = parse_perturbations([{"kind": "push", "start": 0.5, "impulse": 5.0}], "test")
    start = cosim.walking_start(archive)
    duration = start + 2.0
    result = cosim.run_cosim(ROBOT, "mujoco", duration, Command(0.5, 0.0, 0.0), archive=archive,
                             perturbations=perturbations, seed=1)
    assert result.failure is None, result.failure
    assert len(result.time) == round(duration / H)
    fy, fx = result.column("plant.push_fy"), result.column("plant.push_fx")
    on = np.flatnonzero(np.hypot(fx, fy))
    assert result.time[on[0]] == pytest.approx(start + push.start) and len(on) == round(push.duration / H)
    # Left of the heading at the push's start: the force is along the trunk's y axis then.
    assert np.sum(np.hypot(fx, fy)) * H == pytest.approx(5.0, rel=1e-12)
    yaw = float(np.arctan2(fy[on[0]], fx[on[0]]))
    heading = float(result.yaw_roll_pitch()[0][on[0]])
    assert math.remainder(yaw - heading - math.pi / 2, 2 * math.pi) == pytest.approx(0.0, abs=1e-9)
    print("push run:", {k: result.summary()[k] for k in ("fell", "max_tilt", "final_base_height")})


def test_closed_loop_over_a_3cm_step_runs_to_the_end(archive):
    perturbations = Perturbations((Step(0.03, 0.3),), ("test",))
    duration = cosim.walking_start(archive) + 2.0
    result = cosim.run_cosim(ROBOT, "mujoco", duration, Command(0.5, 0.0, 0.0), archive=archive,
                             perturbations=perturbations)
    assert result.failure is None, result.failure
    assert len(result.time) == round(duration / H)
    # The step is in the loop: a front foot loaded beyond the edge stands on the upper level.
    x, z, fz = (result.column(f"plant.foot_{c}.FR") for c in ("x", "z", "fz"))
    on_step = (x > 0.3 + 0.03) & (fz > 5.0)
    print("step run:", {k: result.summary()[k] for k in ("fell", "max_tilt_walking", "final_base_height")},
          f"FR stance samples on the step: {np.count_nonzero(on_step)}, foot z there {np.median(z[on_step]):.4f} m")
    assert np.count_nonzero(on_step) > 20
    assert abs(np.median(z[on_step]) - 0.03) < 0.002  # soft contact: the sphere sinks ~1 mm
