"""`gaits-verify`: the verification suite's command line. Subcommands:

    dynamics   compare `gaits dynamics` with Pinocchio, MuJoCo and Drake at random states
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from . import paths
from .dynamics import DEFAULT_N_STATES, DEFAULT_SEED


def _cmd_dynamics(args: argparse.Namespace) -> int:
    from . import dynamics

    out_dir = Path(args.out_dir)
    runs = []
    for robot in args.robots:
        try:
            runs.append(dynamics.verify_robot(robot, args.states, args.seed, work_dir=out_dir,
                                              use_standin=args.standin,
                                              binary=Path(args.bin) if args.bin else None,
                                              progress=not args.quiet))
        except (paths.MissingBinaryError, paths.MissingRobotError) as err:
            print(f"error: {err}", file=sys.stderr)
            return 2
    txt, js = dynamics.write_report(runs, out_dir, args.states, args.seed)
    print(txt.read_text())
    print(f"report: {txt}\n        {js}")
    failed = [r for run in runs for r in run.rows if not r.passed]
    return 1 if failed else 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="gaits-verify",
        description="Verify the Animal Gaits Rust controller's numerics against independent engines.",
    )
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    dyn = sub.add_parser(
        "dynamics",
        help="compare `gaits dynamics` with Pinocchio, MuJoCo and Drake",
        description=(
            "Draw random states, run `gaits dynamics` on them, evaluate M, b, g, foot positions, "
            "foot Jacobians, J̇v, COM, composite inertia and body poses in Pinocchio, MuJoCo and Drake "
            "(converted to the project's convention), and report the max error per robot x quantity x "
            "engine. Exit status 0 if everything is within tolerances.py, 1 if not, 2 if the binary "
            "or a robot is missing."
        ),
    )
    dyn.add_argument("--robots", nargs="+", default=list(paths.ROBOT_NAMES), metavar="ROBOT",
                     help="robot names (robots/<name>.urdf) or .urdf paths (default: %(default)s)")
    dyn.add_argument("--states", type=int, default=DEFAULT_N_STATES, metavar="N",
                     help="random states per robot (default: %(default)s)")
    dyn.add_argument("--seed", type=int, default=DEFAULT_SEED, help="random seed (default: %(default)s)")
    dyn.add_argument("--out-dir", default=str(paths.REPORT_DIR),
                     help="where states, outputs and dynamics_report.{txt,json} go (default: %(default)s)")
    dyn.add_argument("--bin", default=None, help="the gaits binary (default: $GAITS_BIN or target/release/gaits)")
    dyn.add_argument("--standin", action="store_true",
                     help="do not run the binary: use a MuJoCo-computed output in its place (checks the pipeline "
                          "and the engines against each other)")
    dyn.add_argument("--quiet", action="store_true", help="no progress bars")
    dyn.set_defaults(func=_cmd_dynamics)
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    return args.func(args)


if __name__ == "__main__":
    sys.exit(main())
