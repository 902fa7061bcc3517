"""The actor-critic's rollout half on the C++ core: PPO's action sampling and value
estimates for a batch of observations, without torch.

Collecting a rollout evaluates the network on a few dozen observations per step, where
torch spends most of its time dispatching small operators (on the project's AMD VM
~13-19 ms for 32 observations, more than the worlds' step). rl2._core.PolicyBatch does
the same arithmetic (the layers and weights of rl2.learn.policy's ActorCritic, laid out for an
AVX2/FMA kernel; rl2/policy_batch.h) and releases the GIL, so worlds can be stepped on
several threads. Sampling and log-probabilities are
the torch model's, in numpy:

    raw ~ Normal(mean, exp(log_std)), logp = sum over (v, w) of the Normal's log-density,
    action = raw clipped to [0, v_max] x [-w_max, w_max].

`sync(model)` copies the model's current weights (after every PPO update); the update
itself stays in torch.
"""

from __future__ import annotations

import math
from typing import Tuple

import numpy as np

from rl2 import _core
from rl2.nav.observation import PolicyConfig

_LOG_SQRT_2PI = 0.5 * math.log(2.0 * math.pi)


def network_settings(cfg: PolicyConfig) -> "_core.PolicyNetworkSettings":
    """The C++ network's settings for a PolicyConfig."""
    s = _core.PolicyNetworkSettings()
    for name in ("beams", "frames", "v_max", "w_max", "goal_scale", "goal_clip"):
        setattr(s, name, getattr(cfg, name))
    return s


def network_weights(model) -> dict:
    """The actor's and critic's tensors of a torch ActorCritic as float32 numpy arrays."""
    return {k: v.detach().cpu().float().numpy() for k, v in model.state_dict().items()
            if k.startswith(("actor.", "critic."))}


class RolloutPolicy:
    """A snapshot of an ActorCritic for collecting rollouts (thread-safe: `act` and
    `value` may run on several threads at once, each with its own random generator)."""

    def __init__(self, model):
        self.sync(model)

    def sync(self, model) -> None:
        """Takes the model's current weights, log-std and configuration."""
        self.cfg: PolicyConfig = model.cfg
        self.net = _core.PolicyBatch(network_settings(model.cfg), network_weights(model))
        self.log_std = model.log_std.detach().cpu().float().numpy().copy()
        self.std = np.exp(self.log_std)
        self.hi = np.array([self.cfg.v_max, self.cfg.w_max], dtype=np.float32)
        self.lo = np.array([0.0, -self.cfg.w_max], dtype=np.float32)

    def evaluate(self, scans: np.ndarray, goal: np.ndarray, vel: np.ndarray) -> Tuple[np.ndarray, np.ndarray]:
        """scans [N, frames, beams] in [0, 1], goal [N, 2] [m] robot frame, vel [N, 2] ->
        (the actor's means [N, 2], the critic's values [N]). Each row is computed alone: a
        row's result does not depend on the rest of the batch."""
        return self.net.evaluate(scans, goal, vel)

    def sample(self, mean: np.ndarray, rng: np.random.Generator,
               deterministic: bool = False) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Means [N, 2] -> (actions [N, 2] float64 clipped to the limits, log-probs [N] of
        the raw samples, raw samples [N, 2])."""
        if deterministic:
            raw = mean
        else:
            raw = (mean + self.std * rng.standard_normal(mean.shape, dtype=np.float32)).astype(np.float32)
        z = (raw - mean) / self.std
        logp = (-0.5 * z * z - self.log_std - _LOG_SQRT_2PI).sum(axis=1).astype(np.float32)
        action = np.minimum(np.maximum(raw, self.lo), self.hi).astype(np.float64)
        return action, logp, raw

    def act(self, scans: np.ndarray, goal: np.ndarray, vel: np.ndarray, rng: np.random.Generator,
            deterministic: bool = False) -> Tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """-> (actions, log-probs, raw samples, values): what ActorCritic.act returns, as numpy."""
        mean, value = self.evaluate(scans, goal, vel)
        return self.sample(mean, rng, deterministic) + (value,)

    def value(self, scans: np.ndarray, goal: np.ndarray, vel: np.ndarray) -> np.ndarray:
        """[N] critic values."""
        return self.evaluate(scans, goal, vel)[1]
