"""Frames lost in bursts, and the salts of the simulated perception's random streams.

Every random stream of the simulated perception is
``numpy.random.default_rng([seed, salt, ...])`` with a fixed salt per stream, so a seed
gives the same detections whatever the sea does.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["DETECTION_SALT", "DROPOUT_SALT", "BurstDropout"]

#: Salt of the detection stream (noise, misses, colours, false alarms, sensor noise).
DETECTION_SALT = 0x7E1C_0007
#: Salt of the dropout chain's stream.
DROPOUT_SALT = 0x7E1C_D0D0


class BurstDropout:
    """Frames lost in bursts: a two-state (Gilbert-Elliott) Markov chain, one step a frame.

    In the good state no frame is lost, in the bad state every one is. The chain
    leaves the bad state with ``p_bg = 1 / L`` per step (bursts are geometric with a
    mean of ``L = burst_s / step_s`` steps, at least 1) and enters it with
    ``p_gb = f p_bg / (1 - f)``, so the stationary share of lost frames is ``f``. The
    first state is drawn from the stationary distribution.

    Args:
        fraction: Long-run share of lost frames ``f`` in [0, 1).
        burst_s: Mean burst length.
        step_s: Time between two steps (one frame of the fastest source).
        rng: The chain's own random stream.

    Attributes:
        n_steps: Steps taken so far.
        n_lost: Steps in the bad state.
        bursts: Lengths (in steps) of the bursts that have ended.
    """

    def __init__(self, fraction: float, burst_s: float, step_s: float,
                 rng: np.random.Generator) -> None:
        if not 0.0 <= fraction < 1.0:
            raise ValueError(f"BurstDropout: fraction must be in [0, 1), got {fraction}")
        if not (burst_s > 0.0 and step_s > 0.0):
            raise ValueError(f"BurstDropout: burst_s ({burst_s}) and step_s ({step_s}) must "
                             "be > 0")
        self.fraction = fraction
        self.step_s = step_s
        self.p_bad_to_good = min(1.0, step_s / burst_s)
        self.p_good_to_bad = fraction * self.p_bad_to_good / (1.0 - fraction)
        if self.p_good_to_bad > 1.0:
            raise ValueError(f"BurstDropout: a loss fraction of {fraction} needs bursts of "
                             f"more than {burst_s} s at one step per {step_s} s")
        self._rng = rng
        self._bad = fraction > 0.0 and bool(rng.random() < fraction)
        self._run = 0
        self._next_step = 0
        self.n_steps = 0
        self.n_lost = 0
        self.bursts: list[int] = []

    def _step(self) -> None:
        if self.fraction > 0.0:
            u = float(self._rng.random())
            if self._bad:
                if u < self.p_bad_to_good:
                    self._bad = False
                    self.bursts.append(self._run)
                    self._run = 0
            elif u < self.p_good_to_bad:
                self._bad = True
        self.n_steps += 1
        if self._bad:
            self.n_lost += 1
            self._run += 1

    def lost(self, t_s: float) -> bool:
        """Advance the chain to ``t_s`` (never back) and say whether a frame then is lost."""
        target = math.floor(t_s / self.step_s + 1e-6)
        while self._next_step <= target:
            self._step()
            self._next_step += 1
        return self._bad
