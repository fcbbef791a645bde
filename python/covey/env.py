"""`CoalitionEnv`: a PettingZoo `ParallelEnv` for learning coalition formation, and
`SingleAgentEnv`, a Gymnasium `Env` where one UAV learns and the others follow a scripted policy.

The agents are the scenario's UAVs. Each step is one of the paper's operation rounds (no
physics): the round's targets are drawn, their detectors lead, and every other UAV sees the
proposals it could answer (it holds a required type and passes the credit and trust screen).
Its action is which of them to answer, or none; the leaders then form their coalitions with
covey's method (or your allocator, `method=f`) over the UAVs that answered them, the coalitions
execute (selfish UAVs withhold) and the cooperation credits are updated.

Rewards (`reward=`): `"credit"`, the credit the round gave the UAV; `"utility"`, the paper's
follower utility `ΔC_i − α4 δ_{i,k}`; `"team"`, the share of the round's tasks completed, the same
for every agent. Credits are min–max rescaled each round, so under `"credit"` and `"utility"` the
team's return is at most 0 and answering nobody scores 0: never cooperating is the team's best
outcome there (docs/env.md). Under `"team"` the team optimum is cooperation.

Observation (float32, every value in [0, 1]), for each of the `max_tasks` proposal slots
(proposals by task id): `[offered, requirement per type…, distance, travel time, pay, share]`,
then the UAV's own `[resources per type…, credit, trust, leads]`, then `[round, rounds left]`.
An offer's terms are what its leader pays: `pay` is the credit `ΔC_i = τ_k a_i / (a_leader + a_i)`
the UAV would gain serving with the leader alone (MODEL.md §7a; more members only lower it), and
`share` is `a_i / (a_leader + a_i)`, its part of the task's value `τ_k`. Amounts are squashed as
`x / (1 + x)`; distance is over the field's diameter, travel time over the slowest UAV's time to
cross the field, the round and rounds left over the episode's rounds.
Action: `Discrete(max_tasks + 1)`, 0 = answer none, `k` = answer the k-th proposal (an action
past the proposals offered answers none; `infos[agent]["action_mask"]` marks the valid ones).
"""

from __future__ import annotations

from typing import Any, Dict, List, NamedTuple, Optional, Tuple, Union

try:
    import gymnasium
    import numpy as np
    from gymnasium import spaces
    from pettingzoo import ParallelEnv
except ModuleNotFoundError as _missing:  # pragma: no cover - exercised in a venv without the extra
    raise ModuleNotFoundError(
        f"covey.env needs gymnasium, pettingzoo and numpy ({_missing.name} is missing): "
        "pip install 'covey[env]' (or pip install gymnasium pettingzoo numpy)",
        name=_missing.name,
    ) from _missing

from . import _native
from ._allocator import invoke as _invoke
from ._native import CoveyError, Scenario


SCRIPTED = ("nearest", "first", "pay")
"""The scripted followers of `CoalitionEnv.scripted`."""


class Proposal(NamedTuple):
    """A proposal a UAV may answer (`CoalitionEnv.proposals`)."""

    task: int
    leader: int
    requirement: List[float]
    distance_m: float
    travel_s: float
    pay: float
    """The credit serving with the leader alone would give: the most the proposal can pay."""
    share: float
    """Its part of the task's value, `a_i / (a_leader + a_i)`."""


def _squash(x: Any) -> np.ndarray:
    """Amounts `x ≥ 0` as `x / (1 + x)`, in [0, 1)."""
    x = np.asarray(x, dtype=np.float64).clip(min=0.0)
    return x / (1.0 + x)


class CoalitionEnv(ParallelEnv):
    """The paper's rounds with learning followers (the paper scenario when none is given)."""

    metadata = {"name": "covey_coalition_v0", "render_modes": ["rgb_array"], "render_fps": 2}

    REWARDS = ("credit", "utility", "team")
    PER_OFFER = 5
    """Features per proposal slot besides the requirement: offered, distance, travel time, pay,
    share."""

    def __init__(
        self,
        scenario: Union[Scenario, str, None] = None,
        rounds: int = 30,
        method: Any = None,
        reward: str = "credit",
        render_mode: Optional[str] = None,
        render_size: Tuple[int, int] = (960, 540),
    ):
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"render_mode: expected None or 'rgb_array', got {render_mode!r}")
        if render_mode is not None and not _native.RENDER:
            raise CoveyError(
                "render_mode='rgb_array' needs the package built with its `render` feature: "
                'MATURIN_PEP517_ARGS="--features render" pip install ./python'
            )
        self.render_mode = render_mode
        self._render_size = render_size
        if scenario is None:
            scenario = Scenario.paper()
        elif isinstance(scenario, str):
            scenario = Scenario.resolve(scenario)
        self.scenario = scenario
        if reward not in self.REWARDS:
            raise ValueError(f"reward: expected one of {', '.join(self.REWARDS)}, got {reward!r}")
        self._rounds = rounds
        self._method = method
        self._reward = reward
        # Gymnasium's convention: unseeded resets draw from this, seeded once (`reset`).
        self._np_random: Optional[np.random.Generator] = None
        self._episode_seed = int(scenario.seed)
        self._episode = self._new_episode(self.scenario)
        self._types = len(self._episode.resources)
        self._slots = max(1, self._episode.max_tasks)
        self._radius = self._episode.field_radius_m
        self._ids: List[int] = list(self._episode.uav_ids)
        self.possible_agents = [f"uav_{i}" for i in self._ids]
        self._uid = dict(zip(self.possible_agents, self._ids))
        self.agents: List[str] = []
        size = self._slots * (self._types + self.PER_OFFER) + self._types + 5
        self._obs_space = spaces.Box(low=0.0, high=1.0, shape=(size,), dtype=np.float32)
        self._act_space = spaces.Discrete(self._slots + 1)
        self.state_space = spaces.Box(
            low=0.0, high=1.0, shape=(len(self.possible_agents) * size,), dtype=np.float32
        )
        self._offer: Dict[str, Any] = self._episode.offer()
        # The answers of each round played this episode: what a copy replays (`__getstate__`).
        self._played: List[Dict[int, int]] = []
        self._lookup_for: Any = None
        self._lookup: Tuple[Dict[int, Any], set] = ({}, set())
        speeds = [u[2] for u in self._offer["uavs"] if u[2] > 0]
        self._cross_s = 2.0 * self._radius / (min(speeds) if speeds else 1.0)

    @property
    def episode_seed(self) -> int:
        """The scenario seed of the current (or next, before any reset) episode."""
        return self._episode_seed

    def _new_episode(self, s: Scenario) -> Any:
        native = "credit" if self._reward == "team" else self._reward
        return _native.Episode(s, self._rounds, self._method, native, adapter=_invoke)

    def observation_space(self, agent: str) -> spaces.Box:
        return self._obs_space

    def action_space(self, agent: str) -> spaces.Discrete:
        return self._act_space

    def reset(self, seed: Optional[int] = None, options: Optional[dict] = None) -> Tuple[dict, dict]:
        """Starts a new episode. `reset(seed=n)` plays scenario seed `n` (same seed, same episode)
        and seeds the env's generator with it; `reset()` plays a fresh seed drawn from that
        generator, as Gymnasium's convention asks, so a trainer that resets unseeded sees a new
        episode each time, reproducibly from the first seed. The first reset, if unseeded, plays
        the scenario's own seed and seeds the generator with it."""
        if seed is not None:
            episode_seed = int(seed)
            self._np_random = np.random.default_rng(episode_seed)
        elif self._np_random is None:
            episode_seed = int(self.scenario.seed)
            self._np_random = np.random.default_rng(episode_seed)
        else:
            episode_seed = int(self._np_random.integers(0, 2**63 - 1))
        self._episode_seed = episode_seed
        self._episode = self._new_episode(self.scenario.with_seed(episode_seed))
        self._played = []
        self.agents = list(self.possible_agents)
        self._offer = self._episode.offer()
        return self._observations(), self._infos(None)

    def __getstate__(self) -> Dict[str, Any]:
        """What a copy (`pickle`, `copy.deepcopy`) is rebuilt from: the constructor's arguments,
        the episode's seed and the answers played in it so far, the agents still in it and the
        generator unseeded resets draw from. The native episode is replayed, not copied, so the
        copy steps as the original does under the same actions. A Python `method` must itself
        pickle (a module-level function) for `pickle`; `deepcopy` keeps the same function."""
        return {
            "args": {
                "scenario": self.scenario,
                "rounds": self._rounds,
                "method": self._method,
                "reward": self._reward,
                "render_mode": self.render_mode,
                "render_size": self._render_size,
            },
            "episode_seed": self._episode_seed,
            "played": [dict(a) for a in self._played],
            "agents": list(self.agents),
            "np_random": None if self._np_random is None else self._np_random.bit_generator.state,
        }

    def __setstate__(self, state: Dict[str, Any]) -> None:
        CoalitionEnv.__init__(self, **state["args"])
        self._episode_seed = int(state["episode_seed"])
        self._episode = self._new_episode(self.scenario.with_seed(self._episode_seed))
        for answers in state["played"]:
            self._episode.step(answers)
        self._played = [dict(a) for a in state["played"]]
        self.agents = list(state["agents"])
        self._offer = self._episode.offer()
        if state["np_random"] is not None:
            self._np_random = np.random.default_rng()
            self._np_random.bit_generator.state = state["np_random"]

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
        self._played.append(answers)
        served = {m: c[0] for c in r["coalitions"] for m in c[2] if m != c[1]}
        if self._reward == "team":
            tasks = len(r["coalitions"])
            done_share = sum(1 for c in r["coalitions"] if c[4]) / tasks if tasks else 0.0
            rewards = {ag: float(done_share) for ag in self.agents}
        else:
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
        return {agent: self._observe(agent) for agent in self.agents}

    def _lookups(self) -> Tuple[Dict[int, Any], set]:
        """The offer's UAVs by id and its leaders, built once per offer (not per agent)."""
        if self._lookup_for is not self._offer:
            self._lookup = ({u[0]: u for u in self._offer["uavs"]}, {t[1] for t in self._offer["tasks"]})
            self._lookup_for = self._offer
        return self._lookup

    def _observe(self, agent: str) -> np.ndarray:
        """One agent's observation, every value in [0, 1] (see the module's docstring)."""
        offer = self._offer
        uid = self._uid[agent]
        uavs, leaders = self._lookups()
        o = np.zeros(self._obs_space.shape, dtype=np.float32)
        width = self._types + self.PER_OFFER
        for k, (task, leader, req, dist, travel, pay, share) in enumerate(
            offer["proposals"].get(uid, [])[: self._slots]
        ):
            base = k * width
            o[base] = 1.0
            o[base + 1 : base + 1 + self._types] = _squash(req)
            o[base + 1 + self._types] = min(1.0, dist / (2.0 * self._radius))
            o[base + 2 + self._types] = min(1.0, travel / self._cross_s)
            o[base + 3 + self._types] = _squash(pay)
            o[base + 4 + self._types] = min(1.0, max(0.0, share))
        own = self._slots * width
        u = uavs[uid]
        o[own : own + self._types] = _squash(u[3])
        o[own + self._types] = min(1.0, max(0.0, u[4]))
        o[own + self._types + 1] = min(1.0, max(0.0, u[5]))
        o[own + self._types + 2] = 1.0 if uid in leaders else 0.0
        played = max(0, int(offer.get("round", 1)) - 1)
        o[own + self._types + 3] = min(1.0, played / self._rounds)
        o[own + self._types + 4] = max(0.0, (self._rounds - played) / self._rounds)
        return o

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

    def render(self) -> Optional[np.ndarray]:
        """With `render_mode="rgb_array"`: the last round played (before the first step, the
        round about to be played) drawn by covey's renderer as in `covey render` of rounds —
        the UAVs where the round drew them, each coalition in its colour with its relay links,
        targets coloured by outcome: a `uint8` array of shape (height, width, 3). None without
        a render mode."""
        if self.render_mode is None:
            return None
        w, h = self._render_size
        px, w, h = self._episode.render_rgba(width=w, height=h)
        return np.frombuffer(px, dtype=np.uint8).reshape(h, w, 4)[:, :, :3].copy()

    def state(self) -> np.ndarray:
        """Every possible agent's observation, concatenated in `possible_agents` order (zeros for
        an agent whose episode is over): a point of `state_space`, for centralised critics."""
        parts = [
            self._observe(a) if a in self.agents else np.zeros(self._obs_space.shape, np.float32)
            for a in self.possible_agents
        ]
        return np.concatenate(parts).astype(np.float32)

    def proposals(self, agent: str) -> List[Proposal]:
        """The proposals `agent` may answer this round, in action order (action `k` answers the
        k-th), with their terms unsquashed: task, leader, requirement, distance, travel time,
        pay and share as the observation encodes them."""
        return [Proposal(*p) for p in self._offer.get("proposals", {}).get(self._uid[agent], [])[: self._slots]]

    def scripted(self, agent: str, policy: str = "nearest") -> int:
        """A scripted follower's action for `agent` now, 0 when nothing is offered:
        `"nearest"` answers the nearest proposal (`greedy`), `"first"` the first (the lowest
        task id: the round's earliest target), `"pay"` the one that pays most."""
        offered = self.proposals(agent)
        if policy not in SCRIPTED:
            raise ValueError(f"policy: expected one of {', '.join(SCRIPTED)}, got {policy!r}")
        if not offered:
            return 0
        if policy == "first":
            return 1
        if policy == "pay":
            return 1 + min(range(len(offered)), key=lambda k: (-offered[k].pay, k))
        return 1 + min(range(len(offered)), key=lambda k: (offered[k].distance_m, k))

    def greedy(self, agent: str) -> int:
        """The greedy follower's action for `agent` now: answer the nearest proposal offered
        (0 when none is): `scripted(agent, "nearest")`."""
        return self.scripted(agent, "nearest")


class SingleAgentEnv(gymnasium.Env):
    """One UAV learns, the others follow a scripted policy (`others`, one of
    `CoalitionEnv.scripted`'s: by default `"nearest"`, `CoalitionEnv.greedy`): a Gymnasium
    `Env` over the paper's rounds. Every argument has a default: the paper scenario, its first
    UAV offered a proposal in round 1 (a follower: the paper's U1 and U2 lead, so U3), 30
    rounds, the scenario's method, the credit reward."""

    metadata = {"render_modes": ["rgb_array"], "render_fps": 2}

    def __init__(
        self,
        scenario: Union[Scenario, str, None] = None,
        agent: Optional[str] = None,
        rounds: int = 30,
        method: Any = None,
        reward: str = "credit",
        render_mode: Optional[str] = None,
        others: str = "nearest",
    ):
        if others not in SCRIPTED:
            raise ValueError(f"others: expected one of {', '.join(SCRIPTED)}, got {others!r}")
        self.others = others
        self.env = CoalitionEnv(
            scenario=scenario, rounds=rounds, method=method, reward=reward, render_mode=render_mode
        )
        self.render_mode = render_mode
        if agent is None:
            offered = self.env._offer.get("proposals", {})
            followers = [a for a in self.env.possible_agents if offered.get(self.env._uid[a])]
            agent = (followers or self.env.possible_agents)[0]
        self.agent = agent
        if self.agent not in self.env.possible_agents:
            raise ValueError(f"agent: expected one of {self.env.possible_agents}, got {self.agent!r}")
        self.observation_space = self.env.observation_space(self.agent)
        self.action_space = self.env.action_space(self.agent)
        self._last: Optional[np.ndarray] = None

    def reset(
        self, *, seed: Optional[int] = None, options: Optional[dict] = None
    ) -> Tuple[np.ndarray, Dict[str, Any]]:
        """`CoalitionEnv.reset` (Gymnasium's seeding), seen by the learning UAV."""
        super().reset(seed=seed)
        obs, infos = self.env.reset(seed=seed, options=options)
        self._last = obs[self.agent]
        return obs[self.agent], infos[self.agent]

    def render(self) -> Optional[np.ndarray]:
        """`CoalitionEnv.render`: the last round drawn (`render_mode="rgb_array"`)."""
        return self.env.render()

    def step(self, action: int) -> Tuple[np.ndarray, float, bool, bool, Dict[str, Any]]:
        """Plays one round: the learning UAV answers `action` (0: no answer, k: the k-th
        proposal offered to it, as `info["action_mask"]` allows), every other UAV answers as
        the `others` policy does. Returns Gymnasium's `(observation, reward, terminated,
        truncated, info)` for the learning UAV."""
        actions = {a: self.env.scripted(a, self.others) for a in self.env.agents if a != self.agent}
        actions[self.agent] = int(action)
        obs, rewards, terms, truncs, infos = self.env.step(actions)
        o = obs.get(self.agent, self._last)
        self._last = o
        return (
            o,
            float(rewards.get(self.agent, 0.0)),
            bool(terms.get(self.agent, False)),
            bool(truncs.get(self.agent, False)),
            infos.get(self.agent, {}),
        )


class CentralisedEnv(gymnasium.Env):
    """`CoalitionEnv` as one Gymnasium `Env` with one controller answering for every UAV: the
    observation is `CoalitionEnv.state()` (every UAV's observation, concatenated in
    `possible_agents` order), the action a `MultiDiscrete` of one answer per UAV in that order
    (each as `CoalitionEnv`'s action), the reward the team's: the sum of the UAVs' rewards, or
    under `"team"` the shared reward once. `info["action_mask"]` stacks the UAVs' masks (zeros
    for a UAV whose episode is over). `gymnasium.make("covey/Coalition-v0")` builds it."""

    metadata = {"render_modes": ["rgb_array"], "render_fps": 2}

    def __init__(
        self,
        scenario: Union[Scenario, str, None] = None,
        rounds: int = 30,
        method: Any = None,
        reward: str = "team",
        render_mode: Optional[str] = None,
    ):
        self.env = CoalitionEnv(
            scenario=scenario, rounds=rounds, method=method, reward=reward, render_mode=render_mode
        )
        self.render_mode = render_mode
        agents = self.env.possible_agents
        self.observation_space = self.env.state_space
        self.action_space = spaces.MultiDiscrete([self.env.action_space(a).n for a in agents])

    def _mask(self, infos: Dict[str, dict]) -> np.ndarray:
        n = int(self.action_space.nvec[0]) if len(self.action_space.nvec) else 1
        mask = np.zeros((len(self.env.possible_agents), n), dtype=np.int8)
        for i, a in enumerate(self.env.possible_agents):
            if a in infos:
                mask[i] = infos[a]["action_mask"]
        return mask

    def reset(
        self, *, seed: Optional[int] = None, options: Optional[dict] = None
    ) -> Tuple[np.ndarray, Dict[str, Any]]:
        """`CoalitionEnv.reset` (Gymnasium's seeding): the state and the stacked masks."""
        super().reset(seed=seed)
        _, infos = self.env.reset(seed=seed, options=options)
        return self.env.state(), {"action_mask": self._mask(infos)}

    def step(self, action: Any) -> Tuple[np.ndarray, float, bool, bool, Dict[str, Any]]:
        """Plays one round with `action[i]` the answer of `possible_agents[i]`."""
        answers = np.asarray(action).reshape(-1)
        agents = self.env.possible_agents
        if answers.shape[0] != len(agents):
            raise ValueError(f"action: expected one answer per UAV ({len(agents)}), got {answers.shape[0]}")
        live = set(self.env.agents)
        acts = {a: int(x) for a, x in zip(agents, answers) if a in live}
        _, rewards, _, truncs, infos = self.env.step(acts)
        if self.env._reward == "team":
            reward = next(iter(rewards.values()), 0.0)
        else:
            reward = sum(rewards.values())
        info = {"action_mask": self._mask(infos), "rewards": rewards}
        return self.env.state(), float(reward), False, bool(truncs) and all(truncs.values()), info

    def render(self) -> Optional[np.ndarray]:
        """`CoalitionEnv.render`: the last round drawn (`render_mode="rgb_array"`)."""
        return self.env.render()


# `gymnasium.make("covey/SingleAgent-v0", scenario=..., rounds=...)` and
# `gymnasium.make("covey/Coalition-v0", ...)` once `covey.env` is imported (issue 48); the id
# gives the env a spec, so `check_env` no longer warns that it has none. CoalitionEnv itself is
# a PettingZoo ParallelEnv, which `gymnasium.make` does not build: its id builds CentralisedEnv.
for _id, _entry in (("covey/SingleAgent-v0", "SingleAgentEnv"), ("covey/Coalition-v0", "CentralisedEnv")):
    if _id not in gymnasium.registry:
        gymnasium.register(id=_id, entry_point=f"covey.env:{_entry}")
