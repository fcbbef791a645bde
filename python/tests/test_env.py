"""The PettingZoo environment: PettingZoo's own API test, determinism, the paper's rounds."""

import os

import numpy as np
import pytest
from pettingzoo.test import parallel_api_test

import covey
from covey.env import CoalitionEnv, SingleAgentEnv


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


def test_unseeded_resets_draw_fresh_episodes_reproducibly_from_the_first_seed():
    # Gymnasium's convention (issue 48): reset() after reset(seed=n) is a new episode drawn from
    # the env's generator, seeded by n; the same first seed gives the same sequence.
    def seeds(first):
        env = CoalitionEnv(rounds=2)
        obs, _ = env.reset(seed=first)
        out = [(env.episode_seed, obs["uav_1"].tobytes())]
        for _ in range(3):
            obs, _ = env.reset()
            out.append((env.episode_seed, obs["uav_1"].tobytes()))
        return out

    a = seeds(5)
    assert a[0][0] == 5
    assert len({s for s, _ in a}) == 4, "each unseeded reset plays a new seed"
    assert len({o for _, o in a}) == 4, "and a new episode"
    assert seeds(5) == a
    assert seeds(6) != a
    # Never seeded: the first reset plays the scenario's own seed.
    env = CoalitionEnv(rounds=2)
    env.reset()
    assert env.episode_seed == env.scenario.seed
    env.reset()
    assert env.episode_seed != env.scenario.seed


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
        assert mask[0] == 1 and mask.sum() - 1 == o[0 :: env._types + env.PER_OFFER][: env._slots].sum()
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


def test_the_single_agent_env_passes_gymnasiums_checker():
    from gymnasium.utils.env_checker import check_env

    from covey.env import SingleAgentEnv

    env = SingleAgentEnv()
    check_env(env, skip_render_check=True)
    assert np.isfinite(env.observation_space.high).all() and np.isfinite(env.observation_space.low).all()
    obs, _ = env.reset(seed=4)
    steps, total = 0, 0.0
    done = False
    while not done:
        obs, r, term, trunc, _ = env.step(env.action_space.sample())
        assert env.observation_space.contains(obs)
        total += r
        steps += 1
        done = term or trunc
    assert steps == 30


def test_the_team_reward_pays_cooperation_and_the_state_fits_its_space():
    env = CoalitionEnv(rounds=5, reward="team")
    def team_return(policy):
        env.reset(seed=2)
        total = 0.0
        while env.agents:
            acts = {a: policy(a) for a in env.agents}
            _, rewards, _, _, _ = env.step(acts)
            assert len(set(rewards.values())) <= 1, "the team reward is shared"
            total += next(iter(rewards.values()), 0.0)
            if env.agents:
                assert env.state_space.contains(env.state())
        return total
    none = team_return(lambda a: 0)
    greedy = team_return(env.greedy)
    assert greedy > none, (greedy, none)
    assert np.isfinite(env.observation_space("uav_1").high).all()


def test_each_offer_shows_its_terms():
    """Pay and share: what serving with the leader alone gives; one task's value for all bidders."""
    env = CoalitionEnv(rounds=2)
    obs, _ = env.reset(seed=3)
    offer = env._offer
    by_task = {}
    seen = 0
    for uid, props in offer["proposals"].items():
        for task, leader, req, dist, travel, pay, share in props:
            assert 0.0 < share < 1.0, (uid, task, share)
            assert pay > 0.0
            by_task.setdefault(task, set()).add(round(pay / share, 9))
            seen += 1
    assert seen > 0 and all(len(v) == 1 for v in by_task.values()), by_task
    # The observation holds them, squashed, in every offered slot.
    w = env._types + env.PER_OFFER
    for agent, o in obs.items():
        props = offer["proposals"].get(env._uid[agent], [])
        for k, p in enumerate(props[: env._slots]):
            assert o[k * w + env._types + 3] == pytest.approx(p[5] / (1 + p[5]), rel=1e-6)
            assert o[k * w + env._types + 4] == pytest.approx(p[6], rel=1e-6)


def test_rgb_array_renders_the_round_through_covey():
    from gymnasium.utils.env_checker import check_env

    from covey.env import SingleAgentEnv

    if os.environ.get("COVEY_SKIP_GPU_TESTS") == "1":
        pytest.skip("COVEY_SKIP_GPU_TESTS=1: GPU tests skipped on request")
    if not covey._native.RENDER:
        with pytest.raises(covey.CoveyError, match="--features render"):
            CoalitionEnv(render_mode="rgb_array")
        pytest.fail("this build has no renderer: build with MATURIN_PEP517_ARGS=\"--features render\"")
    env = CoalitionEnv(rounds=2, render_mode="rgb_array", render_size=(320, 180))
    env.reset(seed=1)
    try:
        before = env.render()
    except covey.CoveyError as e:
        pytest.fail(
            f"rendering failed ({e}); a machine without a GPU needs Mesa's lavapipe: "
            "apt-get install -y mesa-vulkan-drivers (or COVEY_SKIP_GPU_TESTS=1)"
        )
    assert before.shape == (180, 320, 3) and before.dtype == np.uint8
    assert len(np.unique(before.reshape(-1, 3), axis=0)) > 20, "a drawn scene, not a blank"
    env.step({a: env.greedy(a) for a in env.agents})
    after = env.render()
    assert after.shape == before.shape and (after != before).any(), "the played round is drawn"
    assert CoalitionEnv(rounds=2).render() is None
    check_env(SingleAgentEnv(rounds=3, render_mode="rgb_array"))
    with pytest.raises(ValueError):
        CoalitionEnv(render_mode="human")


def test_the_single_agent_env_is_registered_with_gymnasium():
    import gymnasium

    env = gymnasium.make("covey/SingleAgent-v0", rounds=3)
    assert env.spec is not None and env.spec.id == "covey/SingleAgent-v0"
    obs, info = env.reset(seed=1)
    assert env.observation_space.contains(obs)
    obs, reward, term, trunc, info = env.step(0)
    assert isinstance(reward, float)
    env.close()


def _episode(env, steps):
    """What a SingleAgentEnv's learner saw over `steps` greedy-answered rounds, as bytes."""
    seen = [env.env._offer["tasks"].__repr__().encode()]
    for _ in range(steps):
        a = env.env.greedy(env.agent)
        obs, reward, term, trunc, _ = env.step(a)
        seen.append(obs.tobytes() + repr(reward).encode())
        if term or trunc:
            break
    return b"".join(seen)


def test_twenty_unseeded_resets_after_a_seed_are_twenty_episodes_and_repeat():
    # Issue 48's must-hold: reset(seed=0), then 20 unseeded resets: 20 distinct episodes; the
    # same 20 again after another reset(seed=0).
    env = SingleAgentEnv(rounds=3)

    def twenty():
        env.reset(seed=0)
        out = []
        for _ in range(20):
            env.reset()
            out.append(_episode(env, 3))
        return out

    first = twenty()
    assert len(set(first)) == 20
    assert twenty() == first


def _play(env, actions):
    out = []
    for a in actions:
        obs, reward, term, trunc, info = env.step(a)
        out.append((obs.tobytes(), reward, term, trunc, info["action_mask"].tobytes()))
    return out


@pytest.mark.parametrize("how", ["pickle", "deepcopy"])
def test_envs_copy_midway_and_the_copies_step_as_the_original(how):
    import copy
    import pickle

    def clone(env):
        return pickle.loads(pickle.dumps(env)) if how == "pickle" else copy.deepcopy(env)

    single = SingleAgentEnv(rounds=8)
    single.reset(seed=3)
    _play(single, [1, 0, 1])
    twin = clone(single)
    assert twin.env.episode_seed == single.env.episode_seed
    later = [1, 1, 0, 1, 0]
    assert _play(twin, later) == _play(single, later)
    # The generator of unseeded resets is copied too: both draw the same next episode.
    twin, (o1, _) = clone(single), single.reset()
    o2, _ = twin.reset()
    assert twin.env.episode_seed == single.env.episode_seed and o1.tobytes() == o2.tobytes()

    multi = CoalitionEnv(rounds=6)
    multi.reset(seed=11)
    for _ in range(2):
        multi.step({a: multi.greedy(a) for a in multi.agents})
    copied = clone(multi)
    assert copied.agents == multi.agents
    for _ in range(4):
        acts = {a: multi.greedy(a) for a in multi.agents}
        assert copied.greedy(multi.agents[0]) == acts[multi.agents[0]]
        a, b = multi.step(acts), copied.step(dict(acts))
        assert [{k: np.asarray(v).tobytes() for k, v in d.items()} for d in a[:1]] == [
            {k: np.asarray(v).tobytes() for k, v in d.items()} for d in b[:1]
        ]
        assert a[1:4] == b[1:4]
    assert copied.agents == multi.agents == []
    # A fresh, never-reset env copies too, and resets as the original does.
    fresh = CoalitionEnv(rounds=2)
    assert clone(fresh).reset()[0]["uav_1"].tobytes() == fresh.reset()[0]["uav_1"].tobytes()


def test_scripted_followers_answer_as_named():
    env = CoalitionEnv(rounds=3)
    env.reset(seed=2)
    offered = [a for a in env.agents if env.proposals(a)]
    assert offered, "some UAV is offered a proposal in round 1"
    for agent in env.agents:
        ps = env.proposals(agent)
        if not ps:
            assert {env.scripted(agent, p) for p in ("nearest", "first", "pay")} == {0}
            continue
        assert env.scripted(agent, "first") == 1
        assert env.greedy(agent) == env.scripted(agent, "nearest")
        assert ps[env.greedy(agent) - 1].distance_m == min(p.distance_m for p in ps)
        assert ps[env.scripted(agent, "pay") - 1].pay == max(p.pay for p in ps)
        assert [p.task for p in ps] == sorted(p.task for p in ps)
    with pytest.raises(ValueError, match="policy"):
        env.scripted(offered[0], "best")
    with pytest.raises(ValueError, match="others"):
        SingleAgentEnv(others="best")
    # The others' policy is the env's: nearest and first differ on some seed.
    def ret(others, seed):
        e = SingleAgentEnv(rounds=10, reward="team", others=others)
        e.reset(seed=seed)
        return sum(e.step(0)[1] for _ in range(10))

    assert any(ret("nearest", s) != ret("first", s) for s in range(5))


def test_the_coalition_id_builds_the_centralised_env_which_plays_coalitionenv():
    import gymnasium
    from gymnasium.utils.env_checker import check_env

    env = gymnasium.make("covey/Coalition-v0", rounds=4)
    assert env.spec is not None and env.spec.id == "covey/Coalition-v0"
    check_env(env.unwrapped, skip_render_check=True)
    ref = CoalitionEnv(rounds=4, reward="team")
    state, info = env.reset(seed=3)
    ref.reset(seed=3)
    assert env.observation_space.contains(state) and np.array_equal(state, ref.state())
    assert info["action_mask"].shape == (len(ref.possible_agents), ref.action_space("uav_1").n)
    done, rounds = False, 0
    while not done:
        acts = {a: ref.scripted(a, "first") for a in ref.agents}
        action = np.array([acts[a] for a in ref.possible_agents])
        state, reward, term, trunc, info = env.step(action)
        _, rewards, _, _, _ = ref.step(acts)
        assert reward == next(iter(rewards.values())) and not term
        done, rounds = trunc, rounds + 1
    assert rounds == 4
    with pytest.raises(ValueError, match="one answer per UAV"):
        env.reset(seed=1)
        env.step(np.array([0]))
