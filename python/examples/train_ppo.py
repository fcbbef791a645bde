"""Trains stable-baselines3's PPO on `SingleAgentEnv` (the paper's U3 learns, the others answer
the nearest proposal) and scores it on held-out seeds beside the scripted baselines: the
experiment of docs/env.md.

    pip install "./python[env]" stable-baselines3
    python python/examples/train_ppo.py --reward credit --minutes 5 --out ppo-credit.zip

Training resets the env once with `--seed` and unseeded after that, as every SB3 trainer does:
each unseeded reset is a fresh episode drawn from the env's generator (Gymnasium's convention),
so the policy sees a new scenario seed every episode; the 63-bit seeds drawn are, with
certainty for practical purposes, none of the evaluation's seeds 0..N-1. Training stops after
`--timesteps` steps or `--minutes` of wall time, whichever comes first; `--minutes 0` means no
time limit.
"""

from __future__ import annotations

import argparse
import time
from typing import List, Optional

import gymnasium

import covey.env  # noqa: F401  (registers covey/SingleAgent-v0)
from baselines import cell, policies, ppo_policy, single_return


class OneEpisode(gymnasium.Wrapper):  # type: ignore[type-arg]
    """Every reset plays `seed`, whatever the trainer asks."""

    def __init__(self, env: gymnasium.Env, seed: int):  # type: ignore[type-arg]
        super().__init__(env)
        self.fixed = seed

    def reset(self, *, seed: Optional[int] = None, options: Optional[dict] = None):  # type: ignore[no-untyped-def]
        return self.env.reset(seed=self.fixed, options=options)


def main(argv: Optional[List[str]] = None) -> None:
    try:
        from stable_baselines3 import PPO
        from stable_baselines3.common.callbacks import BaseCallback
    except ModuleNotFoundError as e:
        raise SystemExit(f"train_ppo.py needs stable-baselines3 ({e.name} is missing): pip install stable-baselines3")

    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--reward", default="credit", choices=["credit", "utility", "team"])
    p.add_argument("--rounds", type=int, default=30)
    p.add_argument("--timesteps", type=int, default=1_000_000)
    p.add_argument("--minutes", type=float, default=5.0)
    p.add_argument("--seed", type=int, default=10_000, help="the first reset's seed and PPO's")
    p.add_argument("--eval-seeds", type=int, default=20, help="held-out seeds 0..N-1")
    p.add_argument("--out", default="ppo-policy.zip")
    p.add_argument(
        "--fixed-seed",
        type=int,
        help="every reset plays this seed: one episode over and over, what unseeded resets did "
        "before issue 48 (for comparison)",
    )
    a = p.parse_args(argv)

    env = gymnasium.make("covey/SingleAgent-v0", rounds=a.rounds, reward=a.reward)
    if a.fixed_seed is not None:
        env = OneEpisode(env, a.fixed_seed)
    model = PPO("MlpPolicy", env, seed=a.seed, device="cpu", verbose=0)
    deadline = time.monotonic() + a.minutes * 60 if a.minutes > 0 else None

    class Clock(BaseCallback):
        def _on_step(self) -> bool:
            return deadline is None or time.monotonic() < deadline

    start = time.monotonic()
    model.learn(total_timesteps=a.timesteps, callback=Clock())
    took = time.monotonic() - start
    seen = env.unwrapped.env.episode_seed
    model.save(a.out)
    print(f"trained {model.num_timesteps} steps in {took:.0f} s (last episode seed {seen}); wrote {a.out}")
    seeds = list(range(a.eval_seeds))
    acts = policies(__import__("numpy").random.default_rng(0))
    print(f"\n{a.reward} return of the learning UAV over held-out seeds 0-{a.eval_seeds - 1}, mean (sd):")
    for name in ["random", "nearest", "first", "pay"]:
        print(f"  {name:8} {cell(single_return(a.reward, acts[name], seeds, a.rounds))}")
    print(f"  {'PPO':8} {cell(single_return(a.reward, ppo_policy(a.out), seeds, a.rounds))}")


if __name__ == "__main__":
    main()
