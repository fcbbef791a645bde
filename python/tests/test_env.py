"""The PettingZoo environment: PettingZoo's own API test, determinism, the paper's rounds."""

import numpy as np
import pytest
from pettingzoo.test import parallel_api_test

import covey
from covey.env import CoalitionEnv


def test_passes_pettingzoos_parallel_api_test():
    parallel_api_test(CoalitionEnv(rounds=6), num_cycles=40)


def play(env, seed, policy):
    obs, infos = env.reset(seed=seed)
    trace = [sorted((a, o.tobytes()) for a, o in obs.items())]
    while env.agents:
        obs, rewards, term, trunc, infos = env.step({a: policy(a, infos[a]) for a in env.agents})
        trace.append(sorted(rewards.items()))
    return trace


def first_offered(agent, info):
    return 1 if info["action_mask"][1] else 0


def test_reset_with_a_seed_is_deterministic():
    env = CoalitionEnv(rounds=4)
    a = play(env, 5, first_offered)
    b = play(env, 5, first_offered)
    c = play(env, 6, first_offered)
    assert a == b and a != c


def test_no_answers_mean_no_followers_and_no_credit():
    env = CoalitionEnv(rounds=3)
    env.reset(seed=1)
    while env.agents:
        _, rewards, _, trunc, infos = env.step({a: 0 for a in env.agents})
        assert all(i["served_task"] is None for i in infos.values())
    assert all(trunc.values())


def test_observations_fit_the_space_and_mask_the_offers():
    env = CoalitionEnv(rounds=2, reward="utility")
    obs, infos = env.reset(seed=2)
    for a, o in obs.items():
        assert env.observation_space(a).contains(o)
        mask = infos[a]["action_mask"]
        assert mask[0] == 1 and mask.sum() - 1 == o[0 :: env._types + 3][: env._slots].sum()
    with pytest.raises(ValueError):
        CoalitionEnv(reward="glory")


def test_answering_every_offer_first_serves_only_those_answered():
    env = CoalitionEnv(rounds=3)
    obs, infos = env.reset(seed=3)
    served_any = False
    while env.agents:
        acts = {a: first_offered(a, infos[a]) for a in env.agents}
        _, _, _, _, infos_next = env.step(acts)
        for a, info in infos_next.items():
            if info["served_task"] is not None:
                served_any = True
                assert acts[a] == 1
        infos = infos_next
    assert served_any
