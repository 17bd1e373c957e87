"""Context for the Rust dynamics benchmark: Pinocchio's time for the same quantities, same run.

`make bench` runs criterion first (`dynamics_all/<robot>`: M + b + g + four feet Jacobians and
J̇v for one state), then this script, which times Pinocchio 4 on the same URDF for the same set of
quantities (crba, nle, computeGeneralizedGravity, four frame Jacobians, four classical frame
accelerations) and prints both medians and their ratio.

Pinocchio is called through its Python bindings, so its figure includes about a microsecond of
binding overhead per call (≈ 13 calls per evaluation); the C++ library alone is faster. The
figure is context, not a like-for-like race.
"""

from __future__ import annotations

import argparse
import json
import statistics
import time

import numpy as np

from .paths import REPO_ROOT, robot_urdf

ROBOTS = ("a1", "aliengo", "laikago")
FEET = ("FR_foot", "FL_foot", "RR_foot", "RL_foot")


def criterion_median_us(robot: str) -> float | None:
    path = REPO_ROOT / "target" / "criterion" / f"dynamics_all_{robot}" / "new" / "estimates.json"
    if not path.is_file():
        return None
    return json.loads(path.read_text())["median"]["point_estimate"] / 1000.0


def pinocchio_median_us(robot: str, repeats: int, batch: int, seed: int = 7) -> float:
    import pinocchio as pin

    model = pin.buildModelFromUrdf(str(robot_urdf(robot)))
    data = model.createData()
    rng = np.random.default_rng(seed)
    q = pin.randomConfiguration(model, model.lowerPositionLimit.clip(-3, 3), model.upperPositionLimit.clip(-3, 3))
    v = rng.normal(size=model.nv)
    a0 = np.zeros(model.nv)
    frames = [model.getFrameId(f) for f in FEET]
    lwa = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED

    def evaluate():
        pin.crba(model, data, q)
        pin.nonLinearEffects(model, data, q, v)
        pin.computeGeneralizedGravity(model, data, q)
        pin.computeJointJacobians(model, data, q)
        pin.updateFramePlacements(model, data)
        for f in frames:
            pin.getFrameJacobian(model, data, f, lwa)
        pin.forwardKinematics(model, data, q, v, a0)
        for f in frames:
            pin.getFrameClassicalAcceleration(model, data, f, lwa)

    for _ in range(batch):
        evaluate()
    samples = []
    for _ in range(repeats):
        t0 = time.perf_counter_ns()
        for _ in range(batch):
            evaluate()
        samples.append((time.perf_counter_ns() - t0) / batch / 1000.0)
    return statistics.median(samples)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m animal_gaits_verify.bench_dynamics", description=__doc__.split("\n\n")[0])
    parser.add_argument("--repeats", type=int, default=50, help="timed batches (median over them)")
    parser.add_argument("--batch", type=int, default=200, help="evaluations per batch")
    args = parser.parse_args(argv)
    print(f"{'robot':<9} {'rust median [us]':>17} {'pinocchio median [us]':>22} {'pinocchio/rust':>15}")
    for robot in ROBOTS:
        rust = criterion_median_us(robot)
        pino = pinocchio_median_us(robot, args.repeats, args.batch)
        ratio = f"{pino / rust:.2f}" if rust else "n/a"
        rust_text = f"{rust:.2f}" if rust else "not run"
        print(f"{robot:<9} {rust_text:>17} {pino:>22.2f} {ratio:>15}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
