"""PlantSetup: how a plant is built differently from the nominal robot on a flat floor (the
perturbations that live in the engine's model: friction, trunk mass and inertia, payloads, motor
strength, terrain). The default PlantSetup() builds today's nominal plant, bit for bit.
"""

from __future__ import annotations

from dataclasses import dataclass

from ..perturbations import Payload, Perturbations, Terrain


@dataclass(frozen=True)
class PlantSetup:
    friction: float | None = None          # ground and feet Coulomb coefficient; None = the robot TOML's
    trunk_mass_scale: float = 1.0           # trunk link mass x this
    trunk_inertia_scale: float = 1.0        # trunk rotational inertia about its COM x this
    motor_strength_scale: float = 1.0       # applied torque and the plant's effort clamp x this
    payloads: tuple[Payload, ...] = ()      # point masses welded to the trunk (trunk frame offsets)
    terrain: Terrain | None = None          # slope, step or rough; None = the plane z = 0
    # Tests only: no gravity, so that a push's momentum change can be measured without contact.
    zero_gravity: bool = False

    @classmethod
    def from_perturbations(cls, perturbations: Perturbations | None) -> "PlantSetup":
        if not perturbations:
            return cls()
        model, friction = perturbations.model, perturbations.friction
        return cls(
            friction=friction.coefficient if friction else None,
            trunk_mass_scale=model.trunk_mass_scale if model else 1.0,
            trunk_inertia_scale=model.trunk_inertia_scale if model else 1.0,
            motor_strength_scale=model.motor_strength_scale if model else 1.0,
            payloads=perturbations.payloads,
            terrain=perturbations.terrain,
        )
