"""Velocity command intake for simulated (or real) bases: validation and a watchdog.

ROS-free: the node feeds it commands with their (simulation) time and asks for the
command to apply now. Non-finite commands are refused (the robot stops); a command older
than `timeout` seconds is dropped (the robot stops) -- the usual base-controller safety.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Optional, Tuple


@dataclass
class CmdWatchdog:
    timeout: float = 0.5  # [s] without a command -> stop
    _cmd: Tuple[float, float] = (0.0, 0.0)
    _stamp: Optional[float] = None
    rejected: int = 0     # commands refused as non-finite
    timeouts: int = 0     # times the watchdog stopped the robot

    def __post_init__(self) -> None:
        if not (self.timeout > 0):
            raise ValueError("cmd timeout must be positive")
        self._expired = True

    def receive(self, v: float, w: float, now: float) -> bool:
        """Stores a command; returns False (and stops the robot) if it is not finite."""
        if not (math.isfinite(v) and math.isfinite(w)):
            self.rejected += 1
            self._cmd = (0.0, 0.0)
            self._stamp = now
            return False
        self._cmd = (float(v), float(w))
        self._stamp = now
        self._expired = False
        return True

    def command(self, now: float) -> Tuple[float, float]:
        """The command to apply at `now`: the latest one, or a stop once it is stale."""
        if self._stamp is None or now - self._stamp > self.timeout:
            if not self._expired:
                self.timeouts += 1
                self._expired = True
            return (0.0, 0.0)
        return self._cmd

    def reset(self) -> None:
        """Forget the last command (e.g. after a simulation reset)."""
        self._stamp = None
        self._cmd = (0.0, 0.0)
        self._expired = True
