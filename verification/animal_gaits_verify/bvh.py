"""A small BVH (Biovision Hierarchy) reader and forward kinematics in numpy, independent of the
Rust parser (core/src/mocap/bvh.rs), so that the dog's footfalls the verification extracts owe
nothing to the planner's code.

Conventions (those of the MANN dog clips, ../shared/notes/motion-matching-and-mocap.md A.1, A.2):

* a joint's local transform is T(OFFSET) · R, with R the product of its rotation channels in the
  order the file lists them (``Zrotation Xrotation Yrotation`` gives R = Rz · Rx · Ry), angles in
  degrees; global = parent global · local;
* the root's position channels are absolute: the root OFFSET is **not** added (in these files it
  differs between capture sessions by up to 0.5 m of height, and without it the stance feet sit at
  y ≈ 0);
* an ``End Site`` becomes a node named ``<parent>_End``, with no channels.

Lengths are returned in the file's units times ``scale`` (the MANN clips are in cm: scale 0.01
gives metres). The frame is the file's (Y up for the MANN clips).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

AXES = {"X": 0, "Y": 1, "Z": 2}


@dataclass
class Node:
    name: str
    parent: int                 # index into Bvh.nodes, -1 for the root
    offset: np.ndarray          # (3,), file units
    channels: list[str]         # e.g. ["Zrotation", "Xrotation", "Yrotation"]
    first_channel: int          # column of its first channel in the motion table


@dataclass
class Bvh:
    nodes: list[Node] = field(default_factory=list)
    frame_time: float = 0.0     # s
    motion: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))  # (frames, channels)

    @property
    def frames(self) -> int:
        return self.motion.shape[0]

    def index(self, name: str) -> int:
        for i, n in enumerate(self.nodes):
            if n.name == name:
                return i
        raise KeyError(f"no joint or end site named {name!r}")


class BvhError(ValueError):
    """A file that is not BVH as this reader understands it; the message says where."""


def parse(text: str) -> Bvh:
    """The hierarchy and motion table of a BVH file's text (CRLF or LF line ends)."""
    tokens = text.split()
    if not tokens or tokens[0] != "HIERARCHY":
        raise BvhError("expected HIERARCHY at the start")
    bvh = Bvh()
    stack: list[int] = []
    n_channels = 0
    i = 1
    pending: tuple[str, int] | None = None   # (name, parent) of the node whose '{' comes next
    while i < len(tokens) and tokens[i] != "MOTION":
        tok = tokens[i]
        if tok in ("ROOT", "JOINT"):
            pending = (tokens[i + 1], stack[-1] if stack else -1)
            i += 2
        elif tok == "End":  # "End Site"
            parent = stack[-1]
            pending = (f"{bvh.nodes[parent].name}_End", parent)
            i += 2
        elif tok == "{":
            if pending is None:
                raise BvhError("'{' without a joint")
            bvh.nodes.append(Node(pending[0], pending[1], np.zeros(3), [], n_channels))
            stack.append(len(bvh.nodes) - 1)
            pending = None
            i += 1
        elif tok == "}":
            stack.pop()
            i += 1
        elif tok == "OFFSET":
            bvh.nodes[stack[-1]].offset = np.array([float(x) for x in tokens[i + 1:i + 4]])
            i += 4
        elif tok == "CHANNELS":
            k = int(tokens[i + 1])
            node = bvh.nodes[stack[-1]]
            node.channels = tokens[i + 2:i + 2 + k]
            node.first_channel = n_channels
            n_channels += k
            i += 2 + k
        else:
            raise BvhError(f"unexpected token {tok!r} in the hierarchy")
    if i >= len(tokens):
        raise BvhError("no MOTION section")
    # MOTION Frames: N Frame Time: dt, then N rows of n_channels numbers.
    if tokens[i + 1] != "Frames:" or tokens[i + 3:i + 5] != ["Frame", "Time:"]:
        raise BvhError("expected 'Frames: N' and 'Frame Time: dt' after MOTION")
    frames = int(tokens[i + 2])
    bvh.frame_time = float(tokens[i + 5])
    values = np.array(tokens[i + 6:], dtype=float)
    if values.size != frames * n_channels:
        raise BvhError(f"{values.size} motion values, expected {frames} frames x {n_channels} channels")
    bvh.motion = values.reshape(frames, n_channels)
    return bvh


def read(path: str | Path) -> Bvh:
    return parse(Path(path).read_text())


def axis_rotations(axis: int, degrees: np.ndarray) -> np.ndarray:
    """(F, 3, 3) rotations about one coordinate axis (0 x, 1 y, 2 z) by the given angles (deg)."""
    a = np.radians(degrees)
    c, s = np.cos(a), np.sin(a)
    R = np.zeros((len(a), 3, 3))
    j, k = [(1, 2), (2, 0), (0, 1)][axis]
    R[:, axis, axis] = 1.0
    R[:, j, j], R[:, j, k], R[:, k, j], R[:, k, k] = c, -s, s, c
    return R


def local_rotations(node: Node, motion: np.ndarray) -> np.ndarray:
    """(F, 3, 3): the product of the node's rotation channels, in the order listed."""
    R = np.broadcast_to(np.eye(3), (motion.shape[0], 3, 3)).copy()
    for k, ch in enumerate(node.channels):
        if ch.endswith("rotation"):
            R = R @ axis_rotations(AXES[ch[0]], motion[:, node.first_channel + k])
    return R


def local_translations(node: Node, motion: np.ndarray) -> np.ndarray:
    """(F, 3): the root's position channels (absolute, see the module doc), else the OFFSET."""
    if node.parent < 0:
        p = np.zeros((motion.shape[0], 3))
        for k, ch in enumerate(node.channels):
            if ch.endswith("position"):
                p[:, AXES[ch[0]]] = motion[:, node.first_channel + k]
        return p
    return np.broadcast_to(node.offset, (motion.shape[0], 3))


def global_positions(bvh: Bvh, names: list[str] | None = None, scale: float = 1.0) -> dict[str, np.ndarray]:
    """World positions (F, 3), times ``scale``, of the named nodes (default: all), by forward
    kinematics over every frame at once."""
    R: list[np.ndarray] = []
    p: list[np.ndarray] = []
    for node in bvh.nodes:  # parents come before children in file order
        r_local, t_local = local_rotations(node, bvh.motion), local_translations(node, bvh.motion)
        if node.parent < 0:
            R.append(r_local)
            p.append(t_local)
        else:
            Rp, pp = R[node.parent], p[node.parent]
            R.append(Rp @ r_local)
            p.append(pp + np.einsum("fij,fj->fi", Rp, t_local))
    wanted = names if names is not None else [n.name for n in bvh.nodes]
    return {name: p[bvh.index(name)] * scale for name in wanted}
