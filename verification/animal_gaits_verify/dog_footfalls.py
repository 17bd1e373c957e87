"""The dog's footfalls, trunk speed and sway from the MANN BVH clips, independent of the Rust planner
(own BVH reader, bvh.py; own contact rule), for gait_stats.py.

**Which frames.** The manifest's locomotion clips (folds.locomotion_clips: category `locomotion` or
`mixed`, with usable ranges), each usable range (0-based frames, end exclusive) a segment of its
own: strides never span two ranges.

**Feet** (legs FR, FL, RR, RL): the End Sites of RightHand, LeftHand, RightFoot, LeftFoot
(../shared/notes/motion-matching-and-mocap.md A.3). **Contact** = the foot is low and slow:

* low: less than CONTACT_HEIGHT above the foot's own ground level, the GROUND_PERCENTILE-th
  percentile of its height over the clip's usable frames. Per foot because the fore End Sites rest
  1.5-2 cm higher than the hind ones (A.3), so one absolute height would give the fore and hind
  feet different rules. 3 cm is about half of the lowest swings in the data: the hind feet lift
  only 5.5-7 cm from a slow walk to 1.7 m/s (A.8);
* slow: the End Site's speed (3-D, central differences) below CONTACT_SPEED. A foot in swing moves
  at 1.1-1.5 m/s even when the dog creeps (< 0.2 m/s) and at 2-8 m/s otherwise (A.8), but a loaded
  hind toe rolls through push-off at 0.1-0.4 m/s in a trot (measured here on D1_009_KAN01_002 at
  1.9 m/s: no hind-foot frame of that clip is below 0.1 m/s), so a tighter speed would cut the
  trot's stance short.

Then gait_classify's chatter filter (runs under 3 frames, 50 ms) acts on these contacts. Before
that filter, over the usable frames, the rule gives each foot a stance fraction of 0.69-0.81 in two
slow clips (D1_ex01_KAN01_001, D1_073_KAN02_002) and 0.24-0.37 in the trot of D1_009_KAN01_002,
near the notes' reference contacts (A.7, A.8: 0.75 / 0.80 fore / hind at 0.15-0.4 m/s, 0.37 / 0.27
at 2.0-2.5 m/s).

**Trunk.** The midpoint of the four leg-root joints (LeftUpLeg, RightUpLeg, LeftArm, RightArm),
the point that corresponds to a robot's trunk centre (A.4: the Hips root sits over the hind legs).
Its horizontal speed is the stride's speed. Its displacement across the heading is the integral of
its horizontal velocity along `left = up × forward` (metrics.lateral_displacement), with forward
the horizontal spine vector (hip-joint midpoint to shoulder-joint midpoint) averaged over
HEADING_AVERAGE_S: the trunk yaws by 1-8° within each stride (A.2), and a heading that turned with
it would count forward speed as sideways speed.

**Hip height** (Froude number): the height of the hip joints (LeftUpLeg, RightUpLeg), median over
the standing frames (all four feet down, trunk slower than STANDING_SPEED) of the clips used; the
notes measured 0.39 m (0.38-0.40) over standing frames (A.4).

**Cache** (the clips are research-only data, so never in the repository): the per-frame arrays of
each clip under target/gait_stats/dog/, rebuilt when the clip file, its ranges or the rule change.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from . import bvh, folds, metrics, paths, tracking
from .conventions import LEGS
from .gait_stats import Footfalls

FOOT_NODES = {"FR": "RightHand_End", "FL": "LeftHand_End", "RR": "RightFoot_End", "RL": "LeftFoot_End"}
HIP_JOINTS = ("LeftUpLeg", "RightUpLeg")
SHOULDER_JOINTS = ("LeftArm", "RightArm")
BVH_METRES = 0.01  # m per BVH unit (cm)
UP_AXIS = 1        # Y up; the floor is the XZ plane
CONTACT_HEIGHT = 0.03   # m above the foot's own ground level
CONTACT_SPEED = 0.5     # m/s
GROUND_PERCENTILE = 2.0
HEADING_AVERAGE_S = 1.0
STANDING_SPEED = 0.15   # m/s: the notes' standing/locomotion boundary (A.5)
CACHE_DIR = paths.REPO_ROOT / "target" / "gait_stats" / "dog"
# Bump when the extraction changes in a way the rule constants do not show.
CACHE_VERSION = 1


@dataclass(frozen=True)
class Segment:
    """One usable range of one clip, per frame."""

    clip: str
    start: int                 # first frame
    frame_time: float          # s
    contacts: np.ndarray       # (n, 4) bool, legs in LEGS order
    speed: np.ndarray          # (n,) m/s, trunk horizontal speed
    lateral: np.ndarray        # (n,) m, trunk displacement across the heading
    hip_height: np.ndarray     # (n,) m

    @property
    def name(self) -> str:
        return f"{self.clip}:{self.start}-{self.start + len(self.speed)}"

    def footfalls(self) -> Footfalls:
        n = len(self.speed)
        time = (self.start + np.arange(n)) * self.frame_time
        return Footfalls(time=time, contacts={leg: self.contacts[:, i] for i, leg in enumerate(LEGS)},
                         speed=self.speed, lateral=self.lateral, segment=self.name)

    def standing(self) -> np.ndarray:
        """(n,) bool: all four feet down and the trunk slower than STANDING_SPEED."""
        return self.contacts.all(axis=1) & (self.speed < STANDING_SPEED)


def usable_ranges(text: str) -> list[tuple[int, int]]:
    """The manifest's `a-b;c-d` (0-based frames, end exclusive) as [(a, b), (c, d)]."""
    out = []
    for part in text.split(";"):
        part = part.strip()
        if part:
            a, b = part.split("-")
            out.append((int(a), int(b)))
    return out


def foot_contacts(height_above_ground: np.ndarray, speed: np.ndarray) -> np.ndarray:
    """The module doc's rule: low (below CONTACT_HEIGHT, m) and slow (below CONTACT_SPEED, m/s)."""
    return (height_above_ground < CONTACT_HEIGHT) & (speed < CONTACT_SPEED)


def horizontal(v: np.ndarray) -> np.ndarray:
    """(F, 3) with the vertical component zeroed."""
    out = np.array(v, dtype=float)
    out[:, UP_AXIS] = 0.0
    return out


def left_of(forward: np.ndarray) -> np.ndarray:
    """up × forward for Y up: (f_z, 0, −f_x), the dog's left (notes A.2)."""
    return np.column_stack([forward[:, 2], np.zeros(len(forward)), -forward[:, 0]])


def smoothed_heading(spine: np.ndarray, frame_time: float) -> np.ndarray:
    """Unit horizontal forward vectors: the spine vector's direction averaged over HEADING_AVERAGE_S."""
    u = horizontal(spine)
    u /= np.linalg.norm(u, axis=1, keepdims=True)
    window = int(round(HEADING_AVERAGE_S / frame_time))
    avg = np.column_stack([tracking.centred_moving_average(u[:, k], window) for k in range(3)])
    return avg / np.linalg.norm(avg, axis=1, keepdims=True)


def extract_clip(path: Path, ranges: list[tuple[int, int]]) -> list[Segment]:
    """The segments (usable ranges) of one BVH clip; the module doc says how each array is made."""
    clip = bvh.read(path)
    dt = clip.frame_time
    pos = bvh.global_positions(clip, [*FOOT_NODES.values(), *HIP_JOINTS, *SHOULDER_JOINTS], BVH_METRES)
    ranges = [(a, min(b, clip.frames)) for a, b in ranges if a < min(b, clip.frames)]
    usable = np.zeros(clip.frames, dtype=bool)
    for a, b in ranges:
        usable[a:b] = True
    contacts = np.empty((clip.frames, len(LEGS)), dtype=bool)
    for i, leg in enumerate(LEGS):
        p = pos[FOOT_NODES[leg]]
        height = p[:, UP_AXIS]
        ground = np.percentile(height[usable], GROUND_PERCENTILE)
        contacts[:, i] = foot_contacts(height - ground, np.linalg.norm(np.gradient(p, dt, axis=0), axis=1))
    hips = 0.5 * (pos[HIP_JOINTS[0]] + pos[HIP_JOINTS[1]])
    shoulders = 0.5 * (pos[SHOULDER_JOINTS[0]] + pos[SHOULDER_JOINTS[1]])
    trunk = 0.5 * (hips + shoulders)
    velocity = horizontal(np.gradient(trunk, dt, axis=0))
    segments = []
    for a, b in ranges:
        forward = smoothed_heading(shoulders[a:b] - hips[a:b], dt)
        sideways = np.einsum("fi,fi->f", velocity[a:b], left_of(forward))
        segments.append(Segment(clip=path.name, start=a, frame_time=dt, contacts=contacts[a:b],
                                speed=np.linalg.norm(velocity[a:b], axis=1),
                                lateral=metrics.lateral_displacement(sideways, dt),
                                hip_height=hips[a:b, UP_AXIS]))
    return segments


def cache_key(path: Path, ranges: list[tuple[int, int]]) -> str:
    st = path.stat()
    return json.dumps({"version": CACHE_VERSION, "size": st.st_size, "mtime_ns": st.st_mtime_ns, "ranges": ranges,
                       "rule": [CONTACT_HEIGHT, CONTACT_SPEED, GROUND_PERCENTILE, HEADING_AVERAGE_S]})


def cached_clip(path: Path, ranges: list[tuple[int, int]], cache_dir: Path = CACHE_DIR) -> list[Segment]:
    """extract_clip, through the per-clip cache in `cache_dir`."""
    key = cache_key(path, ranges)
    file = cache_dir / f"{path.stem}.npz"
    if file.is_file():
        with np.load(file) as z:
            if str(z["key"]) == key:
                return [Segment(clip=path.name, start=int(z[f"start{k}"]), frame_time=float(z["frame_time"]),
                                contacts=z[f"contacts{k}"], speed=z[f"speed{k}"], lateral=z[f"lateral{k}"],
                                hip_height=z[f"hip_height{k}"]) for k in range(int(z["count"]))]
    segments = extract_clip(path, ranges)
    cache_dir.mkdir(parents=True, exist_ok=True)
    arrays = {"key": np.array(key), "count": np.array(len(segments)),
              "frame_time": np.array(segments[0].frame_time if segments else 0.0)}
    for k, s in enumerate(segments):
        arrays.update({f"start{k}": np.array(s.start), f"contacts{k}": s.contacts, f"speed{k}": s.speed,
                       f"lateral{k}": s.lateral, f"hip_height{k}": s.hip_height})
    tmp = file.with_suffix(".tmp.npz")
    np.savez(tmp, **arrays)
    tmp.replace(file)
    return segments


def manifest_clips(manifest: Path) -> dict[str, list[tuple[int, int]]]:
    """{clip file name: usable ranges} of the manifest's locomotion clips (module doc)."""
    _, rows = folds.read_manifest(manifest)
    return {c.name: usable_ranges(c.row["usable_ranges"]) for c in folds.locomotion_clips(rows, str(manifest))}


def load_segments(clips_dir: Path, manifest: Path, only: list[str] | None = None,
                  cache_dir: Path = CACHE_DIR) -> list[Segment]:
    """The segments of the manifest's locomotion clips (or of the clips named in `only`) found in
    `clips_dir`; FileNotFoundError naming the clips that are missing."""
    wanted = manifest_clips(manifest)
    if only is not None:
        unknown = [c for c in only if c not in wanted]
        if unknown:
            raise ValueError(f"not locomotion clips of {manifest}: {', '.join(unknown)}")
        wanted = {c: wanted[c] for c in only}
    missing = [c for c in wanted if not (clips_dir / c).is_file()]
    if missing:
        raise FileNotFoundError(f"clips listed in {manifest} but not in {clips_dir}: {', '.join(missing)}")
    return [s for clip, ranges in wanted.items() for s in cached_clip(clips_dir / clip, ranges, cache_dir)]


def dog_hip_height(segments: list[Segment]) -> float:
    """The module doc's hip height (m): median over the standing frames of all segments."""
    standing = np.concatenate([s.hip_height[s.standing()] for s in segments])
    if not standing.size:
        raise ValueError("no standing frame (four feet down, trunk below "
                         f"{STANDING_SPEED} m/s) to measure the dog's hip height on")
    return float(np.median(standing))
