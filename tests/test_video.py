"""video.py: MuJoCo offscreen rendering of a run to run.mp4 and strip.png, and `gaits-video`.

The clip is short and small (half a second at 320x240) so the test costs a few seconds. Where no
OpenGL backend exists the rendering tests skip locally and fail under CI.
"""

from __future__ import annotations

import tomllib

import numpy as np
import pytest

from conftest import missing_prerequisite

from animal_gaits_verify import conventions, cosim, paths, render_scene, video

ROBOT = "a1"
DT = 1 / 480  # s, the FMU's step, as in a cosim CSV
CLIP = 0.5  # s
SIZE = (320, 240)


def walking_clip(robot: str = ROBOT) -> np.ndarray:
    """A made-up but valid run: the trunk at standing height moving forward 0.3 m while yawing,
    the thighs swinging about the TOML's crouch angles."""
    config = tomllib.loads(paths.robot_urdf(robot).with_suffix(".toml").read_text())
    n = int(round(CLIP / DT))
    s = np.linspace(0.0, 1.0, n)
    qpos = np.zeros((n, conventions.NQ))
    qpos[:, 0] = 0.3 * s
    qpos[:, 2] = config["stand"]["base_height"]
    yaw = 0.4 * s
    qpos[:, 3], qpos[:, 6] = np.cos(yaw / 2), np.sin(yaw / 2)
    qpos[:, conventions.Q_JOINTS] = np.array(config["stand"]["crouch_joint_angles"], dtype=float)
    for leg in range(4):
        qpos[:, 7 + 3 * leg + 1] += 0.3 * np.sin(2 * np.pi * 2 * CLIP * s + np.pi * (leg in (1, 2)))
    return qpos


def render(tmp_path, **kwargs) -> list:
    try:
        return video.render_run(ROBOT, walking_clip(), DT, tmp_path, width=SIZE[0], height=SIZE[1], **kwargs)
    except video.RenderUnavailable as err:
        missing_prerequisite(str(err))


def test_render_run_writes_an_mp4_of_distinct_frames_and_a_labelled_strip(tmp_path):
    import imageio_ffmpeg
    from PIL import Image

    files = render(tmp_path)
    assert [f.name for f in files] == ["run.mp4", "strip.png"]
    assert all(f.is_file() and f.stat().st_size > 1000 for f in files)

    reader = imageio_ffmpeg.read_frames(str(files[0]))
    meta = reader.__next__()
    assert tuple(meta["size"]) == SIZE and meta["fps"] == pytest.approx(video.VIDEO_FPS)
    frames = [np.frombuffer(b, dtype=np.uint8).reshape(SIZE[1], SIZE[0], 3).astype(int) for b in reader]
    assert len(frames) == len(video.frame_rows(int(round(CLIP / DT)), DT, video.VIDEO_FPS)) == int(CLIP * video.VIDEO_FPS)
    # Consecutive frames differ (the legs swing, the grid slides under the tracked trunk), and more
    # so from the first to the last.
    step = [np.mean(np.abs(b - a)) for a, b in zip(frames, frames[1:])]
    assert min(step) > 0.2, step
    assert np.mean(np.abs(frames[-1] - frames[0])) > max(step)
    # The robot is in the picture: its trunk colour (render_scene.TRUNK_RGBA) is, and the camera
    # follows it, so it is near the middle of every frame.
    trunk = np.array(render_scene.TRUNK_RGBA[:3]) * 255
    for frame in (frames[0], frames[-1]):
        mask = np.all(np.abs(frame - trunk) < 90, axis=2)
        assert mask.mean() > 0.01
        rows, cols = np.nonzero(mask)
        assert abs(cols.mean() - SIZE[0] / 2) < SIZE[0] / 4 and abs(rows.mean() - SIZE[1] / 2) < SIZE[1] / 4

    strip = Image.open(files[1])
    tile = (int(SIZE[0] * video.STRIP_SCALE), int(SIZE[1] * video.STRIP_SCALE))
    rows = -(-video.STRIP_FRAMES // video.STRIP_COLUMNS)
    assert strip.size == (video.STRIP_COLUMNS * tile[0], rows * tile[1])
    tiles = np.asarray(strip.convert("RGB")).astype(int)
    first, last = tiles[:tile[1], :tile[0]], tiles[-tile[1]:, -tile[0]:]
    assert np.mean(np.abs(first - last)) > 1.0


def test_strip_only(tmp_path):
    files = render(tmp_path, mp4=False, strip_frames=3)
    assert [f.name for f in files] == ["strip.png"]
    assert not (tmp_path / "run.mp4").exists()


def test_frame_selection():
    # 1 s at 480 Hz shown at 30 fps: every 16th row.
    assert np.array_equal(video.frame_rows(480, 1 / 480, 30), np.arange(30) * 16)
    # Fewer rows than frames: each row once.
    assert np.array_equal(video.frame_rows(3, 0.5, 30), [0, 1, 2])
    assert np.array_equal(video.strip_rows(100, 5), [0, 25, 50, 74, 99])


def test_bad_input_is_a_clear_error(tmp_path):
    with pytest.raises(video.RenderInputError, match=r"\(N, 19\)"):
        video.render_run(ROBOT, np.zeros((5, 18)), DT, tmp_path)
    with pytest.raises(video.RenderInputError, match="dt"):
        video.render_run(ROBOT, walking_clip()[:3], 0.0, tmp_path)
    with pytest.raises(video.RenderInputError, match="not found"):
        video.render_run("no_such_robot", walking_clip()[:3], DT, tmp_path)


def test_gaits_video_renders_a_cosim_csv(archive, tmp_path, capsys):
    run = cosim.run_cosim(ROBOT, "mujoco", 0.25, archive=archive)
    run.write_csv(tmp_path / "cosim.csv")
    qpos, dt = video.qpos_from_cosim_csv(tmp_path / "cosim.csv")
    assert dt == pytest.approx(archive.step_size, rel=1e-12)
    assert np.array_equal(qpos[:, conventions.Q_POS], np.column_stack([run.column(f"base.p[{k}]") for k in (1, 2, 3)]))
    assert np.array_equal(qpos[:, conventions.Q_JOINTS], np.column_stack([run.column(f"q[{k}]") for k in range(1, 13)]))

    code = video.main(["--csv", str(tmp_path / "cosim.csv"), "--robot", ROBOT, "--out", str(tmp_path / "v"),
                       "--size", "160x128", "--no-mp4", "--strip-frames", "2", "--quiet"])
    out = capsys.readouterr()
    if code == 3:
        missing_prerequisite(out.err.strip())
    assert code == 0, out.err
    assert (tmp_path / "v" / "strip.png").is_file()


@pytest.mark.parametrize("args, message", [
    (["--csv", "missing.csv", "--robot", ROBOT], "no such CSV"),
    (["--csv", "x.csv", "--robot", ROBOT, "--size", "100x100"], "multiples of 16"),
    (["--csv", "x.csv", "--robot", ROBOT, "--fps", "0"], "--fps"),
])
def test_gaits_video_misuse_is_a_one_line_error(args, message, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert video.main(args) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and message in err[0]


def test_a_csv_without_the_input_columns_is_rejected(tmp_path):
    (tmp_path / "other.csv").write_text("time,x\n0,1\n1,2\n")
    with pytest.raises(video.RenderInputError, match="not a gaits-cosim CSV"):
        video.qpos_from_cosim_csv(tmp_path / "other.csv")
