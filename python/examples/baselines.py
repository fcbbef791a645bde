"""The baselines of docs/env.md: each scripted policy's team return over held-out seeds, in
`CoalitionEnv` (every UAV follows it) and in `SingleAgentEnv` (the learning UAV follows it, the
others greedy), as the markdown tables the docs print.

    pip install "./python[env]"
    python python/examples/baselines.py            # seeds 0-19, 30 rounds, every reward

Policies: `none` (answer nothing), `random` (uniform over the valid actions; NumPy's generator
seeded 0 once per table, drawn in agent order each round), `nearest` (`CoalitionEnv.greedy`),
`first` (the first proposal offered: the round's earliest target) and `pay` (the proposal that
pays most). `--policy-file F.zip` adds a trained stable-baselines3 PPO policy to the
single-agent table (python/examples/train_ppo.py writes one).
"""

from __future__ import annotations

import argparse
import statistics
from typing import Callable, Dict, List, Optional

import numpy as np

from covey.env import SCRIPTED, CoalitionEnv, SingleAgentEnv

Policy = Callable[[CoalitionEnv, str, np.ndarray], int]
"""`(env, agent, action mask) -> action`."""


def scripted(name: str) -> Policy:
    return lambda env, agent, mask: env.scripted(agent, name)


def random_policy(rng: np.random.Generator) -> Policy:
    return lambda env, agent, mask: int(rng.choice(np.flatnonzero(mask)))


def policies(rng: np.random.Generator) -> Dict[str, Policy]:
    out: Dict[str, Policy] = {"none": lambda env, agent, mask: 0, "random": random_policy(rng)}
    out.update({name: scripted(name) for name in SCRIPTED})
    return out


def team_return(reward: str, policy: str, seeds: List[int], rounds: int) -> List[float]:
    """`CoalitionEnv` with `policy` for every UAV: the team's return per seed (the sum over
    agents; under `team` the shared reward, counted once)."""
    env = CoalitionEnv(rounds=rounds, reward=reward)
    act = policies(np.random.default_rng(0))[policy]
    out = []
    for seed in seeds:
        _, infos = env.reset(seed=seed)
        total = 0.0
        while env.agents:
            actions = {a: act(env, a, infos[a]["action_mask"]) for a in env.agents}
            _, rewards, _, _, infos = env.step(actions)
            total += next(iter(rewards.values())) if reward == "team" else sum(rewards.values())
        out.append(total)
    return out


def single_return(reward: str, act: Policy, seeds: List[int], rounds: int) -> List[float]:
    """`SingleAgentEnv` with the learner following `act`: its return per seed."""
    env = SingleAgentEnv(rounds=rounds, reward=reward)
    out = []
    for seed in seeds:
        _, info = env.reset(seed=seed)
        total, done = 0.0, False
        while not done:
            _, r, term, trunc, info = env.step(act(env.env, env.agent, info["action_mask"]))
            total += r
            done = term or trunc
        out.append(total)
    return out


def cell(values: List[float]) -> str:
    sd = statistics.stdev(values) if len(values) > 1 else 0.0
    return f"{statistics.fmean(values):.3f} ({sd:.3f})"


def ppo_policy(path: str) -> Policy:
    from stable_baselines3 import PPO

    model = PPO.load(path, device="cpu")

    def act(env: CoalitionEnv, agent: str, mask: np.ndarray) -> int:
        obs = env._observe(agent)
        a, _ = model.predict(obs, deterministic=True)
        return int(a)

    return act


def main(argv: Optional[List[str]] = None) -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--seeds", type=int, default=20, help="seeds 0..N-1 (default 20)")
    p.add_argument("--rounds", type=int, default=30)
    p.add_argument("--rewards", default="credit,utility,team")
    p.add_argument("--policy-file", help="a trained PPO policy (.zip) for the single-agent table")
    a = p.parse_args(argv)
    seeds = list(range(a.seeds))
    rewards = a.rewards.split(",")
    names = list(policies(np.random.default_rng(0)))
    print(f"CoalitionEnv, every UAV following the policy: team return, mean (sd) over seeds 0-{a.seeds - 1}\n")
    print("| reward | " + " | ".join(names) + " |")
    print("|---|" + "---:|" * len(names))
    for reward in rewards:
        row = [cell(team_return(reward, n, seeds, a.rounds)) for n in names]
        print(f"| `{reward}` | " + " | ".join(row) + " |")
    trained = ppo_policy(a.policy_file) if a.policy_file else None
    cols = names + (["PPO"] if trained else [])
    print(f"\nSingleAgentEnv (the learner follows the policy, the others nearest): its return\n")
    print("| reward | " + " | ".join(cols) + " |")
    print("|---|" + "---:|" * len(cols))
    for reward in rewards:
        acts = policies(np.random.default_rng(0))
        row = [cell(single_return(reward, acts[n], seeds, a.rounds)) for n in names]
        if trained:
            row.append(cell(single_return(reward, trained, seeds, a.rounds)))
        print(f"| `{reward}` | " + " | ".join(row) + " |")


if __name__ == "__main__":
    main()
