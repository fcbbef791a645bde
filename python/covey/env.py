"""`CoalitionEnv`: a PettingZoo `ParallelEnv` for learning coalition formation.

The agents are the scenario's UAVs. Each step is one of the paper's operation rounds (no
physics): the round's targets are drawn, their detectors lead, and every other UAV sees the
proposals it could answer (it holds a required type and passes the credit and trust screen).
Its action is which of them to answer, or none; the leaders then form their coalitions with
covey's method over the UAVs that answered them, the coalitions execute (selfish UAVs withhold)
and the cooperation credits are updated. The reward is the credit the round gave the UAV
(`reward="credit"`), or the paper's follower utility `ΔC_i − α4 δ_{i,k}` (`reward="utility"`).

Observation (float32), for each of the `max_tasks` proposal slots (proposals by task id):
`[offered, requirement per type…, distance / field radius, travel time s]`, then the UAV's own
`[resources per type…, credit, trust, leads]`. Action: `Discrete(max_tasks + 1)`, 0 = answer
none, `k` = answer the k-th proposal (an action past the proposals offered answers none;
`infos[agent]["action_mask"]` marks the valid ones).
"""

from __future__ import annotations

from typing import Any, Dict, List, Optional, Tuple

import numpy as np
from gymnasium import spaces
from pettingzoo import ParallelEnv

from typing import Union

from . import _native
from ._allocator import invoke as _invoke
from ._native import Scenario


class CoalitionEnv(ParallelEnv):
    """The paper's rounds with learning followers (the paper scenario when none is given)."""

    metadata = {"name": "covey_coalition_v0", "render_modes": []}

    def __init__(
        self,
        scenario: Union[Scenario, str, None] = None,
        rounds: int = 30,
        method: Any = None,
        reward: str = "credit",
    ):
        if scenario is None:
            scenario = Scenario.paper()
        elif isinstance(scenario, str):
            scenario = Scenario.resolve(scenario)
        self.scenario = scenario
        self._rounds = rounds
        self._method = method
        self._reward = reward
        self._episode = _native.Episode(self.scenario, rounds, method, reward, adapter=_invoke)
        self._types = len(self._episode.resources)
        self._slots = max(1, self._episode.max_tasks)
        self._radius = self._episode.field_radius_m
        self._ids: List[int] = list(self._episode.uav_ids)
        self.possible_agents = [f"uav_{i}" for i in self._ids]
        self._uid = dict(zip(self.possible_agents, self._ids))
        self.agents: List[str] = []
        size = self._slots * (self._types + 3) + self._types + 3
        self._obs_space = spaces.Box(low=0.0, high=np.inf, shape=(size,), dtype=np.float32)
        self._act_space = spaces.Discrete(self._slots + 1)
        self._offer: Dict[str, Any] = {}

    def observation_space(self, agent: str) -> spaces.Box:
        return self._obs_space

    def action_space(self, agent: str) -> spaces.Discrete:
        return self._act_space

    def reset(self, seed: Optional[int] = None, options: Optional[dict] = None) -> Tuple[dict, dict]:
        """Starts a new episode; `seed` replaces the scenario's seed (same seed, same episode)."""
        s = self.scenario if seed is None else self.scenario.with_seed(int(seed))
        self._episode = _native.Episode(s, self._rounds, self._method, self._reward, adapter=_invoke)
        self.agents = list(self.possible_agents)
        self._offer = self._episode.offer()
        return self._observations(), self._infos(None)

    def step(self, actions: Dict[str, int]) -> Tuple[dict, dict, dict, dict, dict]:
        if not self.agents:
            raise RuntimeError("the episode is over: call reset()")
        proposals = self._offer["proposals"]
        answers: Dict[int, int] = {}
        for agent, a in actions.items():
            if agent not in self._uid:
                raise KeyError(f"unknown agent {agent!r}")
            offered = proposals.get(self._uid[agent], [])
            a = int(a)
            if 1 <= a <= len(offered):
                answers[self._uid[agent]] = offered[a - 1][0]
        r = self._episode.step(answers)
        served = {m: c[0] for c in r["coalitions"] for m in c[2] if m != c[1]}
        rewards = {ag: float(r["rewards"].get(self._uid[ag], 0.0)) for ag in self.agents}
        self._offer = self._episode.offer()
        obs = self._observations()
        done = bool(r["done"])
        terminations = {ag: False for ag in self.agents}
        truncations = {ag: done for ag in self.agents}
        infos = self._infos(r, served)
        if done:
            self.agents = []
        return obs, rewards, terminations, truncations, infos

    def _observations(self) -> Dict[str, np.ndarray]:
        offer = self._offer
        uavs = {u[0]: u for u in offer["uavs"]}
        leaders = {t[1] for t in offer["tasks"]}
        out = {}
        for agent in self.agents:
            uid = self._uid[agent]
            o = np.zeros(self._obs_space.shape, dtype=np.float32)
            for k, (task, leader, req, dist, travel) in enumerate(offer["proposals"].get(uid, [])[: self._slots]):
                base = k * (self._types + 3)
                o[base] = 1.0
                o[base + 1 : base + 1 + self._types] = req
                o[base + 1 + self._types] = dist / self._radius
                o[base + 2 + self._types] = travel
            own = self._slots * (self._types + 3)
            u = uavs[uid]
            o[own : own + self._types] = u[3]
            o[own + self._types] = max(0.0, u[4])
            o[own + self._types + 1] = u[5]
            o[own + self._types + 2] = 1.0 if uid in leaders else 0.0
            out[agent] = o
        return out

    def _infos(self, r: Optional[dict], served: Optional[Dict[int, int]] = None) -> Dict[str, dict]:
        proposals = self._offer.get("proposals", {})
        infos = {}
        for agent in self.agents:
            uid = self._uid[agent]
            mask = np.zeros(self._slots + 1, dtype=np.int8)
            mask[0] = 1
            mask[1 : 1 + min(self._slots, len(proposals.get(uid, [])))] = 1
            info = {"action_mask": mask, "round": self._offer.get("round")}
            if r is not None:
                info["credit_gain"] = float(r["credit_gain"].get(uid, 0.0))
                info["served_task"] = (served or {}).get(uid)
            infos[agent] = info
        return infos

    def state(self) -> np.ndarray:
        """Every agent's observation, stacked (for centralised critics)."""
        obs = self._observations()
        return np.stack([obs[a] for a in self.agents]) if self.agents else np.zeros((0,) + self._obs_space.shape, np.float32)
