"""`gaits-verify`: the verification suite's command line. Subcommands:

    dynamics   compare `gaits dynamics` with Pinocchio, MuJoCo and Drake at random states
    qp         re-solve the MPC and WBC QPs the controller dumped (OSQP, CasADi, KKT residuals)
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


def _casadi_plugins(args: argparse.Namespace) -> dict:
    plugins = {}
    if args.casadi_solver:
        plugins = {"mpc": args.casadi_solver, "wbc": args.casadi_solver}
    if args.casadi_mpc_solver:
        plugins["mpc"] = args.casadi_mpc_solver
    if args.casadi_wbc_solver:
        plugins["wbc"] = args.casadi_wbc_solver
    return plugins


def _cmd_qp(args: argparse.Namespace) -> int:
    from .qp import load, verify

    directory = Path(args.dir)
    if not load.available_kinds(directory):
        print(f"error: no mpc.jsonl or wbc.jsonl in {directory} (produce them with "
              f"`cargo test --release -p animal_gaits --test locomotion_open_loop`, which writes "
              f"target/tmp/qp_dump_open_loop)", file=sys.stderr)
        return 2
    if args.every < 1 or (args.limit is not None and args.limit < 1):
        print("error: --every and --limit must be >= 1", file=sys.stderr)
        return 2
    try:
        run = verify.verify_dir(directory, every=args.every, limit=args.limit, kinds=args.kinds,
                                plugins=_casadi_plugins(args), stages=args.stages, progress=not args.quiet,
                                jobs=args.jobs)
    except load.DumpFormatError as err:
        print(f"error: malformed dump: {err}", file=sys.stderr)
        return 2
    path = verify.write_report(run, Path(args.out) if args.out else None)
    print(verify.summary_text(run))
    print(f"report: {path}")
    return 0 if run.passed else 1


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

    qp = sub.add_parser(
        "qp",
        help="re-solve the dumped MPC and WBC QPs with OSQP and CasADi and check Rust's KKT residuals",
        description=(
            "For every QP in DIR/mpc.jsonl and DIR/wbc.jsonl (schema animal_gaits.qp_dump.v1): (a) OSQP "
            "re-solves the exported standard form, (b) CasADi rebuilds the MPC / WBC from the raw inputs "
            "alone (WBC dynamics from Pinocchio) and solves it with DAQP (MPC) / qpOASES (WBC), (c) numpy checks the KKT "
            "conditions of Rust's primal and dual solution. Prints a table per check x kind (count, pass "
            "rate, max and p99 error, worst QP) and writes it as JSON. Exit status 0 if every check "
            "passes on every QP, 1 if not, 2 if DIR has no dumps or a dump is malformed."
        ),
    )
    qp.add_argument("dir", metavar="DIR", help="directory with mpc.jsonl and/or wbc.jsonl")
    qp.add_argument("--out", default=None, help="JSON report path (default: DIR/qp_report.json)")
    qp.add_argument("--every", type=int, default=1, metavar="K",
                    help="check every K-th QP of each kind (default: %(default)s)")
    qp.add_argument("--limit", type=int, default=None, metavar="N",
                    help="check at most N QPs of each kind (after --every)")
    qp.add_argument("--kinds", nargs="+", choices=("mpc", "wbc"), default=["mpc", "wbc"])
    qp.add_argument("--stages", nargs="+", choices=("osqp", "casadi", "kkt"), default=["osqp", "casadi", "kkt"],
                    help="which of the three checks to run (default: all)")
    qp.add_argument("--casadi-solver", default=None, metavar="PLUGIN",
                    help="CasADi conic plugin for check (b), both kinds (default: daqp for the MPC, qpoases for "
                         "the WBC; clarabel is refused: it is the solver under test)")
    qp.add_argument("--casadi-mpc-solver", default=None, metavar="PLUGIN", help="plugin for the MPC only")
    qp.add_argument("--casadi-wbc-solver", default=None, metavar="PLUGIN", help="plugin for the WBC only")
    qp.add_argument("--jobs", type=int, default=1, metavar="J",
                    help="worker processes (each builds its CasADi solvers once, ~6 s for the MPC; default: %(default)s)")
    qp.add_argument("--quiet", action="store_true", help="no progress bars")
    qp.set_defaults(func=_cmd_qp)
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    return args.func(args)


if __name__ == "__main__":
    sys.exit(main())
