#!/usr/bin/env python3
"""Generate the SYNTHETIC quadruped motion set in data/ (Python 3 standard library only).

The clips are made up by this program: a procedural dog, not motion capture. They use the BVH
layout of the MANN dog clips (the same joint names, hierarchy and channels: root
``Xposition Yposition Zposition Zrotation Xrotation Yrotation``, every other joint
``Zrotation Xrotation Yrotation``; centimetres, Y up, the dog facing the Hips' local -X, its
left along +Z, 60 fps, CRLF line endings) so that the same reader, forward kinematics and feet
definitions (End Sites of RightHand, LeftHand, RightFoot, LeftFoot) work on both. The bone
lengths are our own round numbers for a dog of that size, not the MANN skeleton's.

How a clip is made:

1. **Body path.** A speed / yaw-rate programme (keyframes, rate-limited to 0.6 m/s² and
   1.5 rad/s²) plus a slow random wobble is integrated into the root's ground path and heading.
2. **Gait.** The gait is chosen from the speed with hysteresis: lateral-sequence walk below
   0.9 m/s (back to walk below 0.8), pace up to 1.5 m/s (back below 1.4), trot above. Each gait
   has a stride frequency, fore and hind duty factors and a lateral phase φ (fore foot
   touchdown after the same-side hind one, as a fraction of the stride) that depend on speed:
   walk φ 0.25 -> 0.19, DF 0.82 -> 0.6, 0.95-1.35 Hz; pace φ 0.06, DF 0.58 -> 0.47, 1.4-1.62 Hz;
   trot φ 0.5, DF fore 0.38 -> 0.30 (hind 0.06 less), 1.9-2.1 Hz. Touchdown phases: left hind
   0, right hind 0.5, left fore φ, right fore φ + 0.5. φ moves towards the new gait's value at
   0.5 per second, so transitions take one to two strides. Standing: all feet down; the dog
   starts stepping above 0.1 m/s; below 0.08 m/s a foot that is down stays down and a swinging
   foot finishes its swing, after which the dog stands.
3. **Irregularity.** Per stride: frequency ×(1 ± 3 %), duty factors ± 0.02, φ ± 0.02 (normal
   σ); per footfall: placement ± 1 cm forward, ± 0.5 cm sideways; swing height ± 10 %; slow
   random wobble of speed (± 0.03 m/s) and yaw rate (± 0.05 rad/s). Seeded: the output is
   deterministic.
4. **Feet.** A stance foot stays where it was put: under its hip or shoulder joint at the
   middle of the stance (from the known body path). A swing foot moves between footholds along a
   smoothstep with a sine-shaped lift (fore 8 cm, hind 7 cm).
5. **Legs.** Analytic two-link inverse kinematics per leg in its abducted plane: the thigh and
   a virtual lower link from knee to End Site (the distal joint is held at a fixed bend). The
   result is converted to ZXY Euler angles; a forward-kinematics check reports how far the End
   Sites are from their targets (legs that cannot reach are clamped).

Usage (from the repository root): ``python3 tools/gen_motion_data.py`` (writes data/*.bvh) or
``--check`` (writes nothing; exits 1 if data/ differs from what the generator produces).
"""

from __future__ import annotations

import argparse
import math
import random
import sys
from pathlib import Path

FPS = 60
DT = 1.0 / FPS
REPO = Path(__file__).resolve().parents[1]
OUT = REPO / "data"
SEED = 20240605

# ----------------------------------------------------------------------------- skeleton (cm)
# (name, parent, offset, end_site): BVH axes, the dog facing -X, left +Z, up +Y.
HIND_L1, HIND_L2, HIND_L3 = 17.0, 19.0, 11.0
FORE_L1, FORE_L2, FORE_L3 = 16.0, 19.0, 8.0
SKELETON = [
    ("Hips", None, (0.0, 0.0, 0.0), None),
    ("Spine", "Hips", (-9.0, 1.0, 0.0), None),
    ("Spine1", "Spine", (-17.0, 0.0, 0.0), None),
    ("Neck", "Spine1", (-16.0, 4.0, 0.0), None),
    ("Head", "Neck", (-10.0, 7.0, 0.0), (-15.0, 0.0, 0.0)),
    ("LeftShoulder", "Spine1", (-16.0, -2.0, 5.0), None),
    ("LeftArm", "LeftShoulder", (0.0, -7.0, 1.0), None),
    ("LeftForeArm", "LeftArm", (0.0, -FORE_L1, 0.0), None),
    ("LeftHand", "LeftForeArm", (0.0, -FORE_L2, 0.0), (0.0, -FORE_L3, 0.0)),
    ("RightShoulder", "Spine1", (-16.0, -2.0, -5.0), None),
    ("RightArm", "RightShoulder", (0.0, -7.0, -1.0), None),
    ("RightForeArm", "RightArm", (0.0, -FORE_L1, 0.0), None),
    ("RightHand", "RightForeArm", (0.0, -FORE_L2, 0.0), (0.0, -FORE_L3, 0.0)),
    ("LeftUpLeg", "Hips", (4.0, -6.0, 5.0), None),
    ("LeftLeg", "LeftUpLeg", (0.0, -HIND_L1, 0.0), None),
    ("LeftFoot", "LeftLeg", (0.0, -HIND_L2, 0.0), (0.0, -HIND_L3, 0.0)),
    ("RightUpLeg", "Hips", (4.0, -6.0, -5.0), None),
    ("RightLeg", "RightUpLeg", (0.0, -HIND_L1, 0.0), None),
    ("RightFoot", "RightLeg", (0.0, -HIND_L2, 0.0), (0.0, -HIND_L3, 0.0)),
    ("Tail", "Hips", (7.0, 0.0, 0.0), None),
    ("Tail1", "Tail", (12.0, 0.0, 0.0), (12.0, 0.0, 0.0)),
]
NAMES = [j[0] for j in SKELETON]
INDEX = {n: i for i, n in enumerate(NAMES)}
PARENT = [INDEX[j[1]] if j[1] else -1 for j in SKELETON]
OFFSET = [j[2] for j in SKELETON]
CHILDREN = {i: [k for k in range(len(SKELETON)) if PARENT[k] == i] for i in range(len(SKELETON))}

ROOT_HEIGHT = 44.0  # cm: hip joints at 38 cm, shoulder joints at 36 cm
FOOT_SOLE = 1.0  # cm: End Site height in stance
HIND_ANKLE_BEND = math.radians(20.0)
FORE_WRIST_BEND = math.radians(15.0)

# Legs: (name, chain root joint, knee, distal, l1, l2, l3, bend, knee_forward, swing height cm)
LEGS = {
    "FR": ("RightArm", "RightForeArm", "RightHand", FORE_L1, FORE_L2, FORE_L3, FORE_WRIST_BEND, False, 8.0),
    "FL": ("LeftArm", "LeftForeArm", "LeftHand", FORE_L1, FORE_L2, FORE_L3, FORE_WRIST_BEND, False, 8.0),
    "RR": ("RightUpLeg", "RightLeg", "RightFoot", HIND_L1, HIND_L2, HIND_L3, HIND_ANKLE_BEND, True, 7.0),
    "RL": ("LeftUpLeg", "LeftLeg", "LeftFoot", HIND_L1, HIND_L2, HIND_L3, HIND_ANKLE_BEND, True, 7.0),
}
LEG_ORDER = ("FR", "FL", "RR", "RL")


# ----------------------------------------------------------------------------- 3x3 algebra
def matmul(a, b):
    return [[sum(a[i][k] * b[k][j] for k in range(3)) for j in range(3)] for i in range(3)]


def matvec(a, v):
    return [sum(a[i][k] * v[k] for k in range(3)) for i in range(3)]


def transpose(a):
    return [[a[j][i] for j in range(3)] for i in range(3)]


def rot_x(t):
    c, s = math.cos(t), math.sin(t)
    return [[1, 0, 0], [0, c, -s], [0, s, c]]


def rot_y(t):
    c, s = math.cos(t), math.sin(t)
    return [[c, 0, s], [0, 1, 0], [-s, 0, c]]


def rot_z(t):
    c, s = math.cos(t), math.sin(t)
    return [[c, -s, 0], [s, c, 0], [0, 0, 1]]


IDENTITY = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]


def euler_zxy(r):
    """(z, x, y) in degrees with r = Rz(z)·Rx(x)·Ry(y), the BVH channel order Z X Y."""
    x = math.asin(max(-1.0, min(1.0, r[2][1])))
    z = math.atan2(-r[0][1], r[1][1])
    y = math.atan2(-r[2][0], r[2][2])
    return math.degrees(z), math.degrees(x), math.degrees(y)


def from_euler_zxy(z, x, y):
    return matmul(matmul(rot_z(math.radians(z)), rot_x(math.radians(x))), rot_y(math.radians(y)))


def add(a, b):
    return [a[0] + b[0], a[1] + b[1], a[2] + b[2]]


def sub(a, b):
    return [a[0] - b[0], a[1] - b[1], a[2] - b[2]]


def scale(a, s):
    return [a[0] * s, a[1] * s, a[2] * s]


def smoothstep(x):
    x = max(0.0, min(1.0, x))
    return x * x * (3.0 - 2.0 * x)


# ----------------------------------------------------------------------------- gait model
def gait_params(gait, v):
    """(stride frequency Hz, fore DF, hind DF, lateral phase) of a gait at speed v (m/s)."""
    if gait == "walk":
        s = min(max(v, 0.0), 0.85) / 0.85
        df = 0.82 - 0.22 * s
        return 0.95 + 0.45 * min(v, 0.9), df, df, 0.25 - 0.06 * s
    if gait == "pace":
        s = min(max(v - 0.85, 0.0), 0.6) / 0.6
        df = 0.58 - 0.11 * s
        return 1.40 + 0.40 * min(max(v - 0.85, 0.0), 0.6), df, df, 0.06
    s = min(max(v - 1.5, 0.0), 0.8) / 0.8
    df_fore = 0.38 - 0.08 * s
    return 1.90 + 0.25 * min(max(v - 1.5, 0.0), 0.8), df_fore, df_fore - 0.06, 0.5


def next_gait(gait, v):
    """Gait choice with hysteresis."""
    if gait == "walk":
        return "pace" if v > 0.9 else "walk"
    if gait == "pace":
        if v > 1.5:
            return "trot"
        return "walk" if v < 0.8 else "pace"
    return "pace" if v < 1.4 else "trot"


# ----------------------------------------------------------------------------- clip programmes
# Keyframes (time s, forward speed m/s, yaw rate rad/s); the command is held between keys.
CLIPS = {
    "synthetic_walk_01": [(0, 0, 0), (1.5, 0.3, 0), (7, 0.55, 0), (10, 0.55, 0.3), (13, 0.45, -0.25),
                          (16, 0.0, 0), (18, 0.0, 0)],
    "synthetic_ramp_up_01": [(0, 0, 0), (1.5, 0.15, 0)] + [(1.5 + k, 0.15 + 2.15 * k / 20.0, 0) for k in range(1, 21)]
                            + [(24.5, 2.3, 0), (25.5, 0.0, 0), (29, 0.0, 0)],
    "synthetic_pace_01": [(0, 0, 0), (1, 1.1, 0), (5, 1.1, 0.35), (8, 1.0, -0.3), (11, 1.3, 0), (14, 0.95, 0),
                          (16, 0.0, 0), (18, 0.0, 0)],
    "synthetic_trot_01": [(0, 0, 0), (1, 1.8, 0), (4, 2.1, 0.0), (7, 2.2, 0.4), (10, 1.8, -0.35), (13, 2.0, 0),
                          (15, 0.0, 0), (18, 0.0, 0)],
    "synthetic_ramp_down_01": [(0, 0, 0), (1, 2.3, 0), (4.5, 2.3, 0)]
                              + [(4.5 + k, 2.3 - 2.3 * k / 20.0, 0) for k in range(1, 21)] + [(26.5, 0.0, 0)],
}
ACCEL = 0.6  # m/s^2
YAW_ACCEL = 1.5  # rad/s^2


def command_at(keys, t):
    v, w = keys[0][1], keys[0][2]
    for k in keys:
        if k[0] <= t:
            v, w = k[1], k[2]
    return v, w


def body_path(keys, rng):
    """Per frame: (x, z, heading angle a, forward speed v, yaw rate w); heading vector
    f = (-cos a, 0, sin a) in BVH axes (a = 0: facing -X)."""
    duration = keys[-1][0]
    n = int(round(duration * FPS)) + 1
    v = w = 0.0
    x = z = a = 0.0
    wob_v = wob_w = 0.0
    out = []
    for i in range(n):
        t = i * DT
        vc, wc = command_at(keys, t)
        # Slow random wobble (Ornstein-Uhlenbeck, about 1 s correlation), none when standing.
        wob_v += -wob_v * DT + 0.03 * math.sqrt(2 * DT) * rng.gauss(0, 1)
        wob_w += -wob_w * DT + 0.05 * math.sqrt(2 * DT) * rng.gauss(0, 1)
        target_v = vc + (wob_v if vc > 0 else 0.0)
        target_w = wc + (wob_w if vc > 0 else 0.0)
        v += max(-ACCEL * DT, min(ACCEL * DT, target_v - v))
        w += max(-YAW_ACCEL * DT, min(YAW_ACCEL * DT, target_w - w))
        v = max(v, 0.0)
        out.append((x, z, a, v, w))
        f = (-math.cos(a), math.sin(a))
        x += 100.0 * v * f[0] * DT
        z += 100.0 * v * f[1] * DT
        a += w * DT
    return out


def gait_schedule(path, rng):
    """Per frame: stance flags per leg, gait name, global stride phase, and the bob phase."""
    gait = "walk"
    standing = True
    planted = {leg: True for leg in LEG_ORDER}
    p = 0.0
    phi = gait_params("walk", 0.0)[3]
    jitter = (1.0, 0.0, 0.0, 0.0)
    f_s, dff_s, dfh_s = gait_params("walk", 0.0)[:3]
    frames = []
    for (_, _, _, v, _) in path:
        gait = next_gait(gait, v)
        f, dff, dfh, phi_t = gait_params(gait, v)
        # First-order lag (0.3 s) on frequency and duty factors; phi at 0.5 per second.
        k = DT / 0.3
        f_s += k * (f - f_s)
        dff_s += k * (dff - dff_s)
        dfh_s += k * (dfh - dfh_s)
        phi += max(-0.5 * DT, min(0.5 * DT, phi_t - phi))
        fj, dj_f, dj_h, pj = jitter
        df = {"FR": dff_s + dj_f, "FL": dff_s + dj_f, "RR": dfh_s + dj_h, "RL": dfh_s + dj_h}
        off = {"RL": 0.0, "RR": 0.5, "FL": phi + pj, "FR": phi + pj + 0.5}
        if standing and v > 0.1:
            standing = False
            planted = {leg: False for leg in LEG_ORDER}
            # Start just before the left hind lifts off: every foot is then in stance.
            p = df["RL"] - 1e-3
        if standing:
            stance = {leg: True for leg in LEG_ORDER}
        else:
            p_new = p + f_s * fj * DT
            if math.floor(p_new) > math.floor(p):  # a new stride: new jitter
                jitter = (1.0 + 0.03 * rng.gauss(0, 1), 0.02 * rng.gauss(0, 1), 0.02 * rng.gauss(0, 1),
                          0.02 * rng.gauss(0, 1))
            p = p_new
            stance = {leg: planted[leg] or ((p - off[leg]) % 1.0) < df[leg] for leg in LEG_ORDER}
            if v < 0.08:
                # Stopping: feet that are down stay down; swinging feet land first.
                planted = {leg: planted[leg] or stance[leg] for leg in LEG_ORDER}
                if all(planted.values()):
                    standing = True
        frames.append((stance, gait, p, standing))
    return frames


# ----------------------------------------------------------------------------- kinematics
def body_pose(path_i, sched_i):
    """Root position (cm) and the local rotation matrices of the non-leg joints."""
    x, z, a, v, w = path_i
    _, gait, p, standing = sched_i
    amp = {"walk": 0.4, "pace": 0.5, "trot": 1.2}[gait] * (0.0 if standing else 1.0)
    height = ROOT_HEIGHT - 1.0 * min(v, 2.3) / 2.3 - amp * math.cos(4 * math.pi * p)
    pitch = math.radians(1.2) * math.sin(4 * math.pi * p) * (0.0 if standing else 1.0)
    roll_amp = {"walk": 1.5, "pace": 2.5, "trot": 1.0}[gait] * (0.0 if standing else 1.0)
    roll = math.radians(roll_amp) * math.sin(2 * math.pi * p)
    root_rot = matmul(matmul(rot_y(a), rot_z(pitch)), rot_x(roll))
    local = {name: IDENTITY for name in NAMES}
    local["Hips"] = root_rot
    bend = 0.15 * w  # spine bends into turns (about the local vertical)
    local["Spine"] = rot_y(0.5 * bend)
    local["Spine1"] = rot_y(0.5 * bend)
    local["Neck"] = rot_z(math.radians(-10.0 + 2.0 * math.sin(4 * math.pi * p)))
    local["Head"] = rot_z(math.radians(15.0))
    wag = math.radians(8.0) * math.sin(2 * math.pi * p) * (0.0 if standing else 1.0)
    local["Tail"] = matmul(rot_z(math.radians(25.0)), rot_y(wag))
    local["Tail1"] = rot_z(math.radians(-10.0))
    return [x, height, z], local


def forward_kinematics(root_pos, local):
    """Global rotation and position of every joint (cm)."""
    g_rot, g_pos = [None] * len(NAMES), [None] * len(NAMES)
    for i, name in enumerate(NAMES):
        if PARENT[i] < 0:
            g_rot[i], g_pos[i] = local[name], list(root_pos)
        else:
            pr, pp = g_rot[PARENT[i]], g_pos[PARENT[i]]
            g_pos[i] = add(pp, matvec(pr, OFFSET[i]))
            g_rot[i] = matmul(pr, local[name])
    return g_rot, g_pos


def end_site(g_rot, g_pos, name):
    site = SKELETON[INDEX[name]][3]
    return add(g_pos[INDEX[name]], matvec(g_rot[INDEX[name]], site))


def solve_leg(leg, parent_rot, joint_pos, target):
    """Local rotations (root joint, knee, distal) putting the End Site at `target`."""
    _, _, _, l1, l2, l3, bend, knee_forward, _ = LEGS[leg]
    d = matvec(transpose(parent_rot), sub(target, joint_pos))  # in the parent frame
    # Abduction about local X so that the leg plane contains d.
    abd = math.atan2(-d[2], -d[1])  # rotates (0, -1, 0) towards (0, d_y, d_z)
    ra = rot_x(abd)
    b = math.hypot(d[1], d[2])  # along the abducted "down"
    a = d[0]  # along +X (backwards)
    # Virtual lower link from knee to End Site with the distal joint bent by `bend` forwards.
    lv = math.sqrt(l2 * l2 + l3 * l3 + 2 * l2 * l3 * math.cos(bend))
    gamma = math.atan2(-l3 * math.sin(bend), l2 + l3 * math.cos(bend))
    dist = math.hypot(a, b)
    dist = max(abs(l1 - lv) + 1e-3, min(dist, 0.999 * (l1 + lv)))
    theta_d = math.atan2(a, b)
    alpha = math.acos(max(-1.0, min(1.0, (l1 * l1 + dist * dist - lv * lv) / (2 * l1 * dist))))
    theta1 = theta_d - alpha if knee_forward else theta_d + alpha
    knee = (l1 * math.sin(theta1), l1 * math.cos(theta1))
    theta2 = math.atan2(a - knee[0], b - knee[1])
    theta_shank = theta2 - gamma
    return matmul(ra, rot_z(theta1)), rot_z(theta_shank - theta1), rot_z(-bend)


# ----------------------------------------------------------------------------- one clip
def make_clip(name, keys, rng):
    path = body_path(keys, rng)
    sched = gait_schedule(path, rng)
    n = len(path)
    poses = [body_pose(path[i], sched[i]) for i in range(n)]
    # Ground point under each leg's chain root joint, per frame (body without legs).
    ground = {leg: [] for leg in LEG_ORDER}
    for root_pos, local in poses:
        g_rot, g_pos = forward_kinematics(root_pos, local)
        for leg in LEG_ORDER:
            jp = g_pos[INDEX[LEGS[leg][0]]]
            ground[leg].append([jp[0], FOOT_SOLE, jp[2]])
    # Footholds: one per stance run, under the joint at the middle of the run.
    targets = {leg: [None] * n for leg in LEG_ORDER}
    for leg in LEG_ORDER:
        runs, i = [], 0
        while i < n:
            j = i
            while j < n and sched[j][0][leg] == sched[i][0][leg]:
                j += 1
            runs.append((i, j, sched[i][0][leg]))
            i = j
        holds = {}
        for (i, j, st) in runs:
            if st:
                m = (i + j - 1) // 2
                g = ground[leg][m]
                a = path[m][2]
                fwd, left = (-math.cos(a), math.sin(a)), (math.sin(a), math.cos(a))
                e_f, e_l = rng.gauss(0, 1.0), rng.gauss(0, 0.5)
                holds[i] = [g[0] + e_f * fwd[0] + e_l * left[0], FOOT_SOLE, g[2] + e_f * fwd[1] + e_l * left[1]]
                for k in range(i, j):
                    targets[leg][k] = holds[i]
        lift = LEGS[leg][8]
        for r, (i, j, st) in enumerate(runs):
            if st:
                continue
            start = holds.get(runs[r - 1][0]) if r > 0 else ground[leg][i]
            end = holds.get(runs[r + 1][0]) if r + 1 < len(runs) else ground[leg][j - 1]
            h = lift * (1.0 + 0.1 * rng.gauss(0, 1))
            for k in range(i, j):
                s = (k - i + 1) / (j - i + 1)
                e = smoothstep(s)
                pos = add(scale(start, 1 - e), scale(end, e))
                pos[1] = FOOT_SOLE + h * math.sin(math.pi * s)
                targets[leg][k] = pos
    # Inverse kinematics, then channels.
    rows, worst = [], 0.0
    for i in range(n):
        root_pos, local = poses[i]
        g_rot, g_pos = forward_kinematics(root_pos, local)
        for leg in LEG_ORDER:
            root_j, knee_j, distal_j = LEGS[leg][:3]
            parent_rot = g_rot[PARENT[INDEX[root_j]]]
            r1, r2, r3 = solve_leg(leg, parent_rot, g_pos[INDEX[root_j]], targets[leg][i])
            local[root_j], local[knee_j], local[distal_j] = r1, r2, r3
        # Round to what the file stores, then check the feet by forward kinematics.
        angles = [euler_zxy(local[nm]) for nm in NAMES]
        angles = [tuple(round(x, 2) for x in e) for e in angles]
        rp = [round(x, 2) for x in root_pos]
        check = {nm: from_euler_zxy(*angles[k]) for k, nm in enumerate(NAMES)}
        g_rot, g_pos = forward_kinematics(rp, check)
        for leg in LEG_ORDER:
            e = sub(end_site(g_rot, g_pos, LEGS[leg][2]), targets[leg][i])
            worst = max(worst, math.sqrt(e[0] ** 2 + e[1] ** 2 + e[2] ** 2))
        rows.append(rp + [x for e in angles for x in e])
    gaits = {}
    for s in sched:
        key = "stand" if s[3] else s[1]
        gaits[key] = gaits.get(key, 0) + 1
    return rows, worst, gaits


# ----------------------------------------------------------------------------- BVH text
def number(x):
    """A channel value with at most two decimals and no trailing zeros."""
    t = f"{x:.2f}".rstrip("0").rstrip(".")
    return "0" if t in ("-0", "") else t


def bvh_text(rows):
    out = ["HIERARCHY"]

    def fmt(v):
        return " ".join(f"{x:g}" for x in v)

    def joint(i, depth):
        pad = "  " * depth
        name, _, offset, site = SKELETON[i]
        out.append(f"{pad}{'ROOT' if depth == 0 else 'JOINT'} {name}")
        out.append(f"{pad}{{")
        out.append(f"{pad}  OFFSET {fmt(offset)}")
        if depth == 0:
            out.append(f"{pad}  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation")
        else:
            out.append(f"{pad}  CHANNELS 3 Zrotation Xrotation Yrotation")
        for c in CHILDREN[i]:
            joint(c, depth + 1)
        if site is not None:
            out.append(f"{pad}  End Site")
            out.append(f"{pad}  {{")
            out.append(f"{pad}    OFFSET {fmt(site)}")
            out.append(f"{pad}  }}")
        out.append(f"{pad}}}")

    joint(0, 0)
    out.append("MOTION")
    out.append(f"Frames:\t{len(rows)}")
    out.append("Frame Time:\t0.0166667")
    for r in rows:
        out.append(" ".join(number(x) for x in r))
    return "\r\n".join(out) + "\r\n"


def generate():
    rng = random.Random(SEED)
    files, report = {}, []
    for name, keys in CLIPS.items():
        rows, worst, gaits = make_clip(name, keys, rng)
        files[f"{name}.bvh"] = bvh_text(rows)
        share = ", ".join(f"{g} {100 * c / len(rows):.0f}%" for g, c in sorted(gaits.items()))
        report.append(f"{name}.bvh: {len(rows)} frames ({len(rows) / FPS:.1f} s), {share}; "
                      f"worst End Site error {worst:.2f} cm")
    return files, report


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--check", action="store_true", help="write nothing; exit 1 if data/ is out of date")
    ap.add_argument("--out", type=Path, default=OUT)
    args = ap.parse_args(argv)
    files, report = generate()
    print("\n".join(report))
    if args.check:
        stale = [n for n, text in files.items()
                 if not (args.out / n).is_file() or (args.out / n).read_bytes() != text.encode()]
        if stale:
            print(f"out of date: {', '.join(stale)} (run python3 tools/gen_motion_data.py)", file=sys.stderr)
            return 1
        print("data/ is up to date")
        return 0
    args.out.mkdir(parents=True, exist_ok=True)
    for n, text in files.items():
        (args.out / n).write_bytes(text.encode())
    print(f"wrote {len(files)} clips to {args.out} ({sum(len(t) for t in files.values()) / 1e6:.2f} MB)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
