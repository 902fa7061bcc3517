"""A Gymnasium-compatible single-robot view of the crowd world, for users who bring their
own RL code (rl2's own trainer uses the vectorized CrowdNavEnv directly).

    import gymnasium as gym
    from rl2.learn.gym_env import CrowdNavGymEnv
    env = CrowdNavGymEnv(stage=StageConfig(robots=1, pedestrians=30))
    obs, info = env.reset(seed=0)
    obs, reward, terminated, truncated, info = env.step(env.action_space.sample())

Observation: Dict(scans [frames, beams] in [0, 1], goal [2] m in the robot frame,
vel [2]); action: Box([0, -w_max], [v_max, w_max]).
"""

from __future__ import annotations

from typing import Optional

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from rl2.learn.crowd_env import CrowdNavEnv, RewardConfig, StageConfig
from rl2.nav.observation import PolicyConfig


class CrowdNavGymEnv(gym.Env):
    metadata = {"render_modes": []}

    def __init__(self, stage: Optional[StageConfig] = None, policy: PolicyConfig = PolicyConfig(),
                 reward: RewardConfig = RewardConfig()):
        self.stage = stage or StageConfig(robots=1)
        if self.stage.robots != 1:
            raise ValueError("CrowdNavGymEnv controls one robot: use StageConfig(robots=1)")
        self.policy, self.reward = policy, reward
        self.observation_space = spaces.Dict({
            "scans": spaces.Box(0.0, 1.0, (policy.frames, policy.beams), np.float32),
            "goal": spaces.Box(-np.inf, np.inf, (2,), np.float32),
            "vel": spaces.Box(-np.inf, np.inf, (2,), np.float32),
        })
        self.action_space = spaces.Box(np.array([0.0, -policy.w_max], np.float32),
                                       np.array([policy.v_max, policy.w_max], np.float32))
        self.env: Optional[CrowdNavEnv] = None

    def _one(self, obs):
        return {k: v[0] for k, v in obs.items()}

    def reset(self, *, seed: Optional[int] = None, options=None):
        super().reset(seed=seed)
        s = int(self.np_random.integers(1 << 31)) if seed is None else seed
        self.env = CrowdNavEnv(self.stage, seed=s, policy=self.policy, reward=self.reward)
        return self._one(self.env.reset()), {}

    def step(self, action):
        if self.env is None:
            raise RuntimeError("call reset() first")
        a = np.clip(np.asarray(action, dtype=np.float64).reshape(1, 2), self.action_space.low, self.action_space.high)
        obs, r, d, infos = self.env.step(a)
        info = infos[0] if infos else {}
        outcome = info.get("outcome")
        return self._one(obs), float(r[0]), outcome in ("success", "collision"), outcome == "timeout", info
