"""What the viewer and the video show around the robot: colours, a camera that follows the
trunk, and a grid on the floor.

The MuJoCo plant's floor is a plain grey plane (plants/mujoco.py), and a camera that follows the
trunk over a plain floor makes a walking robot look as if it walked on the spot. The grid is
drawn as extra scene geoms (not model geoms), so the simulated model stays exactly the plant's:

    paint(model)                                      # once: colours and headlight (not physics)
    tracking_camera(cam, model, trunk_body)          # once
    mujoco.mjv_updateScene(...)                       # every frame
    add_floor_grid(scene, trunk_xy)                   # every frame, after the update
"""

from __future__ import annotations

import numpy as np

# Camera: from behind-left of the robot and above, at a distance proportional to the robot's size
# (MuJoCo's model.stat.extent), so that the whole robot and about one stride of floor around it
# are in the picture for the A1 as for the larger Aliengo and Laikago.
CAMERA_AZIMUTH = 135.0      # deg, MuJoCo's convention: 90 looks along +y, 180 along -x
CAMERA_ELEVATION = -20.0    # deg, negative looks down
CAMERA_DISTANCE_PER_EXTENT = 1.7

# Grid: lines every GRID_SPACING m over +-GRID_HALF_EXTENT m around the robot, snapped to world
# multiples of the spacing, so the lines stay still in the world as the robot passes over them.
GRID_SPACING = 0.25         # m, about a quarter of a trot stride at 1 m/s: motion is visible
GRID_HALF_EXTENT = 4.0      # m, beyond what the camera shows of the floor at CAMERA_DISTANCE_PER_EXTENT
GRID_LINE_HALF_WIDTH = 0.004  # m
GRID_LINE_HEIGHT = 0.0005   # m above the floor, so the lines are not z-fighting with the plane
GRID_RGBA = (0.35, 0.35, 0.4, 1.0)

# Colours: the URDFs' collision geoms are all MuJoCo's default grey, as is the floor. Right legs
# blue and left legs red make the gait's footfall pattern readable (a trot moves FR with RL).
FLOOR_RGBA = (0.82, 0.82, 0.78, 1.0)
TRUNK_RGBA = (0.95, 0.6, 0.15, 1.0)
RIGHT_LEG_RGBA = (0.2, 0.4, 0.85, 1.0)
LEFT_LEG_RGBA = (0.85, 0.25, 0.25, 1.0)
FOOT_RGBA = (0.1, 0.1, 0.1, 1.0)
# The model has no lights, only MuJoCo's headlight (ambient 0.1, diffuse 0.4): too dark to read
# the legs against the floor.
HEADLIGHT_AMBIENT = 0.35
HEADLIGHT_DIFFUSE = 0.65


def paint(model) -> None:
    """Set the rendering colours and headlight of a MuJoCo plant model (geom names from the
    URDFs: trunk_collision, <LEG>_{hip,thigh,calf,foot}_collision, and the plant's floor).
    Only rgba and visual fields change: the dynamics and contacts are untouched."""
    for g in range(model.ngeom):
        name = model.geom(g).name
        if name == "floor":
            rgba = FLOOR_RGBA
        elif name.startswith("trunk"):
            rgba = TRUNK_RGBA
        elif name.endswith("foot_collision"):
            rgba = FOOT_RGBA
        elif name[:2] in ("FR", "RR"):
            rgba = RIGHT_LEG_RGBA
        elif name[:2] in ("FL", "RL"):
            rgba = LEFT_LEG_RGBA
        else:
            continue
        model.geom_rgba[g] = rgba
    model.vis.headlight.ambient[:] = HEADLIGHT_AMBIENT
    model.vis.headlight.diffuse[:] = HEADLIGHT_DIFFUSE


def tracking_camera(cam, model, trunk_body: int) -> None:
    """Make `cam` (an MjvCamera) a tracking camera on the trunk body."""
    import mujoco

    cam.type = mujoco.mjtCamera.mjCAMERA_TRACKING
    cam.trackbodyid = int(trunk_body)
    cam.fixedcamid = -1
    cam.azimuth = CAMERA_AZIMUTH
    cam.elevation = CAMERA_ELEVATION
    cam.distance = CAMERA_DISTANCE_PER_EXTENT * float(model.stat.extent)


def grid_cell(center_xy) -> tuple[int, int]:
    """The grid node nearest to `center_xy`, in grid steps: the grid drawn around it is the same
    for every point that has the same cell."""
    return tuple(int(round(float(c) / GRID_SPACING)) for c in center_xy[:2])


def grid_lines(center_xy) -> list[tuple[np.ndarray, np.ndarray]]:
    """(position, half-size) of each grid line box around `center_xy`."""
    cx, cy = (k * GRID_SPACING for k in grid_cell(center_xy))
    n = int(round(GRID_HALF_EXTENT / GRID_SPACING))
    offsets = np.arange(-n, n + 1) * GRID_SPACING
    lines = []
    for o in offsets:
        lines.append((np.array([cx, cy + o, GRID_LINE_HEIGHT]), np.array([GRID_HALF_EXTENT, GRID_LINE_HALF_WIDTH, GRID_LINE_HEIGHT])))
        lines.append((np.array([cx + o, cy, GRID_LINE_HEIGHT]), np.array([GRID_LINE_HALF_WIDTH, GRID_HALF_EXTENT, GRID_LINE_HEIGHT])))
    return lines


def add_floor_grid(scene, center_xy) -> int:
    """Append the grid's geoms to an MjvScene (as many as fit); returns how many were added."""
    import mujoco

    identity = np.eye(3).flatten()
    rgba = np.array(GRID_RGBA, dtype=np.float32)
    added = 0
    for pos, size in grid_lines(center_xy):
        if scene.ngeom >= scene.maxgeom:
            break
        mujoco.mjv_initGeom(scene.geoms[scene.ngeom], mujoco.mjtGeom.mjGEOM_BOX, size, pos, identity, rgba)
        scene.ngeom += 1
        added += 1
    return added
