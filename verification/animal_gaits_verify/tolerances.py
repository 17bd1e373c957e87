"""The one file of tolerances for the verification suite. Every value carries its justification.

Error norms (used for every comparison; the same definition for every engine and robot):

    absolute:  e = max_i |x_i - r_i|                      (max over all entries of one state)
    relative:  e = max_i |x_i - r_i| / max(max_i |r_i|, floor)

The relative norm divides by the largest entry of the REFERENCE quantity at that state, not
entry by entry: entries of M, b or g that are zero by structure (e.g. a hip-to-other-leg
coupling) would make an entry-wise ratio meaningless. `floor` is a magnitude in SI units
below which the reference is considered "small" and the error is judged absolutely instead
(b is close to zero at small velocities, and a relative error of a near-zero vector says nothing).

The reported error of a quantity is the max of e over all states.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Tolerance:
    kind: str          # "relative" or "absolute"
    value: float
    floor: float = 0.0  # only for "relative"
    why: str = ""


def error(candidate, reference, tol: Tolerance) -> float:
    """The error of one state's quantity under the norm of `tol` (see the module docstring)."""
    candidate = np.asarray(candidate, dtype=float)
    reference = np.asarray(reference, dtype=float)
    if candidate.shape != reference.shape:
        raise ValueError(f"shape mismatch: {candidate.shape} vs {reference.shape}")
    diff = float(np.max(np.abs(candidate - reference))) if candidate.size else 0.0
    if tol.kind == "absolute":
        return diff
    scale = max(float(np.max(np.abs(reference))) if reference.size else 0.0, tol.floor)
    return diff / scale


_RUST_WHY = (
    "the issue asks for 1e-9 relative, and nothing argues for looser: the three engines agree to ~1e-14 "
    "and the Rust model was measured at <= 2e-14 from each of them, so any gap above 1e-9 is a Rust "
    "modelling or convention error, not round-off."
)

# Rust `gaits dynamics` against each engine (converted to the project's convention).
RUST_VS_ENGINE: dict[str, Tolerance] = {
    "total_mass": Tolerance("relative", 1e-12, 1.0,
        "the same decimal masses summed in f64 in a different order differ by a few ulp (1e-16); "
        "1e-12 still catches any missing or invented link (>= 1e-4 relative)."),
    "M": Tolerance("relative", 1e-9, 1.0, "M: " + _RUST_WHY + " max|M| is the total mass (13-25 kg), so the floor of 1 never binds."),
    "b": Tolerance("relative", 1e-9, 1.0, "b: " + _RUST_WHY + " Floor 1 N: b is quadratic in v and near zero at slow states."),
    "g": Tolerance("relative", 1e-9, 1.0, "g: " + _RUST_WHY + " max|g| = m|g| (130-250 N), so the floor never binds."),
    "foot_jdot_v": Tolerance("relative", 1e-9, 1.0,
        "J̇v is a velocity-squared term like b (tens of m/s^2 at 10 rad/s joint rates); same bound, "
        "floor 1 m/s^2 for slow states."),
    "com_inertia": Tolerance("relative", 1e-9, 1e-3,
        "same argument as M; floor 1e-3 kg m^2 is below the smallest composite inertia of these robots, so it does not bind."),
    "foot_pos": Tolerance("absolute", 1e-9,
        why="1 nm: positions are O(1 m) here (base within 1 m of the origin), so this is the 1e-9 relative bound; "
            "f64 chains of 4 transforms round off at ~1e-15 m."),
    "foot_jac": Tolerance("absolute", 1e-9,
        why="entries are lever arms in m (or 0/1), O(1), so absolute 1e-9 is the 1e-9 relative bound."),
    "com": Tolerance("absolute", 1e-9, why="1 nm, as for foot_pos."),
    "body_pos": Tolerance("absolute", 1e-9, why="1 nm, as for foot_pos."),
    "body_rot": Tolerance("absolute", 1e-9,
        why="rotation entries are in [-1, 1], so absolute is relative; 1e-9 as for the other quantities."),
}

# Engine against engine (both converted to the project's convention). This guards the engine
# loading and the conventions.py transforms themselves: if it fails, Rust results are not judged.
_ENGINE_VALUE = 1e-11
_ENGINE_WHY = (
    "the notes measured <= 1e-15 on 5 states; over 200 random states per robot (velocities up to 10 rad/s) "
    "the worst observed was 5.6e-14 (com_inertia via Drake, whose inertia about the world origin loses "
    "~m r^2 / I * eps when shifted to the COM) and 1.7e-14 for b, so 1e-11 leaves a margin of ~200, while a "
    "convention error (e.g. the missing Ṫv term, ~0.3) is 10 orders larger."
)
ENGINE_VS_ENGINE: dict[str, Tolerance] = {
    name: Tolerance(t.kind, _ENGINE_VALUE, t.floor, _ENGINE_WHY) for name, t in RUST_VS_ENGINE.items()
}
ENGINE_VS_ENGINE["total_mass"] = Tolerance("relative", 1e-12, 1.0, RUST_VS_ENGINE["total_mass"].why)

# Self-test sizes (not tolerances, but kept here with the bounds they must exceed).
SELF_TEST_M_PERTURBATION = 1e-6
SELF_TEST_M_PERTURBATION_WHY = (
    "an absolute 1e-6 kg m^2 change of one M entry is a relative 1e-6/25 >= 4e-8 change, 40x the 1e-9 bound: "
    "the check must fail; if it did not, the comparison would be vacuous."
)

# Finite-difference checks of the DEFINITIONS of J̇v and b in the project's convention (tests only):
# central differences along the constant-v motion with step h.
FINITE_DIFFERENCE_STEP = 1e-5
FINITE_DIFFERENCE = Tolerance("relative", 1e-6, 1.0,
    "a central difference with h = 1e-5 s has truncation error ~h^2 |x'''| ~ 1e-10 * O(1e3) and round-off "
    "~1e-16/h = 1e-11, so 1e-6 is safe; a wrong convention (e.g. the missing Ṫv term) gives O(0.1).")
