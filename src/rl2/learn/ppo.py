"""Proximal Policy Optimization pieces: GAE and the clipped-surrogate update.

`compute_gae` is plain numpy and tested against hand-computed returns
(test/python/test_ppo.py); `ppo_update` runs the epochs over minibatches.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch


def compute_gae(rewards: np.ndarray, values: np.ndarray, dones: np.ndarray, last_values: np.ndarray,
                gamma: float = 0.99, lam: float = 0.95):
    """Generalized advantage estimation over a rollout of T steps for N agents.

    rewards, values, dones: [T, N] (dones[t] = the episode ended *at* step t, after
    rewards[t]); last_values: [N] values of the observations after the last step.
    Returns (advantages, returns), both [T, N]; returns = advantages + values.
    """
    T = rewards.shape[0]
    adv = np.zeros_like(rewards, dtype=np.float64)
    gae = np.zeros(rewards.shape[1], dtype=np.float64)
    for t in reversed(range(T)):
        next_v = last_values if t == T - 1 else values[t + 1]
        nonterminal = 1.0 - dones[t]
        delta = rewards[t] + gamma * next_v * nonterminal - values[t]
        gae = delta + gamma * lam * nonterminal * gae
        adv[t] = gae
    return adv, adv + values


@dataclass
class PPOConfig:
    clip: float = 0.1            # Long et al.'s ratio clip
    epochs: int = 4              # passes over each rollout
    minibatch: int = 1024        # samples per gradient step
    lr: float = 3e-4             # Adam learning rate
    value_coef: float = 0.5      # weight of the value loss
    entropy_coef: float = 0.0    # entropy bonus (0: the learned log-std does the exploring)
    max_grad_norm: float = 0.5   # gradient clipping
    bf16: bool = False           # autocast the scan towers to bfloat16 (fast on AMX / AVX512-BF16 CPUs)


def ppo_update(model, optimizer, batch: dict, cfg: PPOConfig, rng: np.random.Generator) -> dict:
    """batch: tensors scans [B, F, beams], goal [B, 2], vel [B, 2], raw [B, 2], logp [B],
    adv [B], ret [B]. Returns mean losses and the approximate KL."""
    n = batch["adv"].shape[0]
    adv = batch["adv"]
    adv = (adv - adv.mean()) / (adv.std() + 1e-8)
    stats = {"policy_loss": 0.0, "value_loss": 0.0, "entropy": 0.0, "approx_kl": 0.0, "clip_frac": 0.0}
    steps = 0
    for _ in range(cfg.epochs):
        order = torch.from_numpy(rng.permutation(n))
        for start in range(0, n, cfg.minibatch):
            idx = order[start:start + cfg.minibatch]
            with torch.autocast("cpu", dtype=torch.bfloat16, enabled=cfg.bf16):
                logp, ent, val = model.evaluate(batch["scans"][idx], batch["goal"][idx], batch["vel"][idx],
                                                batch["raw"][idx])
            ratio = torch.exp(logp - batch["logp"][idx])
            a = adv[idx]
            pg = -torch.min(ratio * a, torch.clamp(ratio, 1 - cfg.clip, 1 + cfg.clip) * a).mean()
            vl = 0.5 * (batch["ret"][idx] - val).pow(2).mean()
            loss = pg + cfg.value_coef * vl - cfg.entropy_coef * ent.mean()
            optimizer.zero_grad()
            loss.backward()
            torch.nn.utils.clip_grad_norm_(model.parameters(), cfg.max_grad_norm)
            optimizer.step()
            with torch.no_grad():
                stats["policy_loss"] += pg.item()
                stats["value_loss"] += vl.item()
                stats["entropy"] += ent.mean().item()
                stats["approx_kl"] += (batch["logp"][idx] - logp).mean().item()
                stats["clip_frac"] += ((ratio - 1).abs() > cfg.clip).float().mean().item()
            steps += 1
    return {k: v / max(steps, 1) for k, v in stats.items()}
