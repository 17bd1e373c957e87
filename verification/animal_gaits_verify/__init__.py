"""Verification of the Animal Gaits Rust controller against independent engines.

Modules:
    paths        where the repo, the robots and the Rust binary are
    tolerances   the one place where pass/fail thresholds are written
    urdf         a small, engine-independent reader of the robot URDFs
    engines      load a URDF into MuJoCo, Drake and Pinocchio; evaluate in each engine's own coordinates
    conventions  the explicit coordinate transforms between the project's convention and each engine's
    dynamics     the comparison of `gaits dynamics` output with the engines
    cli          the `gaits-verify` command
"""

__version__ = "0.1.0"
