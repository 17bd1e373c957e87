"""Random streams of one run: every random perturbation draws from its own numpy Generator, derived
from the run's seed and the stream's name, so adding noise does not change the random commands of
the same seed (and the other way round)."""

from __future__ import annotations

import numpy as np

# Fixed stream numbers: changing one changes every seeded run's draws.
STREAMS = {"sensor_noise": 1, "random_commands": 2}


def generator(seed: int, stream: str) -> np.random.Generator:
    """The Generator of `stream` (a STREAMS name) for the run seed `seed` (an integer >= 0)."""
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ValueError(f"a run seed is an integer >= 0, got {seed!r}")
    return np.random.default_rng(np.random.SeedSequence([int(seed), STREAMS[stream]]))
