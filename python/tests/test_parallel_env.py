"""The parallel env's PettingZoo conventions, seeding, starts, infos and bad input."""
import copy
import math
import pickle

import numpy as np
import pytest

import rodcarry

AGENTS = ["robot_1", "robot_2"]
# A start in the middle of the room: no wall within five steps of it.
MIDDLE = (0.0, 0.0, 0.0)


def random_episode(env, seed, max_steps=2000):
    """(observations per step, rewards, the last infos) of one episode under
    seeded random actions."""
    rng = np.random.default_rng(seed)
    obs, _ = env.reset(seed=seed)
    trace = [np.stack([obs[a] for a in AGENTS])]
    rewards = []
    for _ in range(max_steps):
        actions = {a: int(rng.integers(4)) for a in env.agents}
        obs, rew, term, trunc, infos = env.step(actions)
        trace.append(np.stack([obs[a] for a in AGENTS]))
        rewards.append(rew["robot_1"])
        if not env.agents:
            return np.stack(trace), rewards, infos
    raise AssertionError("the episode did not end within the horizon")


def test_reset_returns_observations_and_infos_by_agent():
    env = rodcarry.parallel_env()
    assert env.possible_agents == AGENTS
    assert env.agents == []
    obs, infos = env.reset(seed=1)
    assert env.agents == AGENTS
    assert set(obs) == set(infos) == set(AGENTS)
    for a in AGENTS:
        assert obs[a].shape == (18,) and obs[a].dtype == np.float32
        assert env.observation_space(a).contains(obs[a])
        assert infos[a]["step"] == 0 and infos[a]["outcome"] == "running"
    # Each robot sees itself first, then the rod, then its teammate.
    np.testing.assert_array_equal(obs["robot_1"][0:6], obs["robot_2"][12:18])
    np.testing.assert_array_equal(obs["robot_1"][6:12], obs["robot_2"][6:12])
    np.testing.assert_array_equal(env.state(), obs["robot_1"])


def test_spaces():
    env = rodcarry.parallel_env()
    for a in AGENTS:
        space = env.observation_space(a)
        assert space.shape == (18,) and space.dtype == np.float32
        assert np.all(space.low == -np.inf) and np.all(space.high == np.inf)
        act = env.action_space(a)
        assert act.n == 4
        for _ in range(20):
            assert act.contains(act.sample())
        assert not act.contains(4) and not act.contains(-1)
    assert env.state_space.shape == (18,)
    with pytest.raises(ValueError, match="robot_3.*expected robot_1 or robot_2"):
        env.action_space("robot_3")


def test_step_returns_five_dicts_and_agents_leave_at_the_end():
    env = rodcarry.parallel_env()
    trace, rewards, infos = random_episode(env, seed=3)
    assert env.agents == []
    end = infos["robot_1"]
    assert end["outcome"] in ("success", "wall", "timeout")
    assert end["step"] == len(rewards)
    # The reward's parts add up to the team reward of every step.
    assert sum(end["reward_parts"].values()) == pytest.approx(rewards[-1])
    assert all(r == pytest.approx(-0.1) for r in rewards[:-1])
    with pytest.raises(RuntimeError, match="episode ended.*reset"):
        env.step({"robot_1": 0, "robot_2": 0})


def test_step_keys_and_types():
    env = rodcarry.parallel_env()
    env.reset(seed=2)
    out = env.step({"robot_1": 0, "robot_2": 1})
    assert len(out) == 5
    obs, rew, term, trunc, infos = out
    for d in out:
        assert set(d) == set(AGENTS)
    for a in AGENTS:
        assert obs[a].shape == (18,) and obs[a].dtype == np.float32
        assert isinstance(rew[a], float) and isinstance(term[a], bool)
        assert isinstance(trunc[a], bool)
        assert infos[a]["step"] == 1
        assert set(infos[a]["reward_parts"]) == {"success", "wall", "step"}
        assert math.isfinite(infos[a]["potential"]) and infos[a]["distance_to_go"] > 0
    assert rew["robot_1"] == rew["robot_2"] == pytest.approx(-0.1)
    # The infos are separate dicts per agent.
    infos["robot_1"]["step"] = 99
    assert infos["robot_2"]["step"] == 1


def test_truncation_at_the_horizon():
    env = rodcarry.parallel_env(set={"task.horizon": 5})
    assert env.horizon == 5
    env.reset(options={"pose": MIDDLE})
    for t in range(5):
        obs, rew, term, trunc, infos = env.step({"robot_1": 0, "robot_2": 1})
        assert not any(term.values())
        assert all(trunc.values()) == (t == 4)
    assert infos["robot_1"]["outcome"] == "timeout" and env.agents == []


def test_seeding_gives_identical_episodes():
    a, b = rodcarry.parallel_env(), rodcarry.parallel_env()
    ta, ra, _ = random_episode(a, seed=11)
    tb, rb, _ = random_episode(b, seed=11)
    np.testing.assert_array_equal(ta, tb)
    assert ra == rb
    tc, _, _ = random_episode(a, seed=12)
    assert not np.array_equal(ta[0], tc[0])
    # reset() without a seed continues the seeded stream: the same in both envs.
    a.reset(seed=5)
    b.reset(seed=5)
    for _ in range(3):
        oa, _ = a.reset()
        ob, _ = b.reset()
        np.testing.assert_array_equal(oa["robot_1"], ob["robot_1"])


def test_start_distributions():
    paper = rodcarry.parallel_env(starts="paper")
    for seed in range(10):
        _, infos = paper.reset(seed=seed)
        x, y, phi, th1, th2 = infos["robot_1"]["start"]
        # Paper starts: both headings perpendicular to the rod, the same side.
        assert math.isclose(math.cos(th1 - th2), 1, abs_tol=1e-9)
        assert math.isclose(math.cos(th1 - phi), 0, abs_tol=1e-9)
    with pytest.raises(ValueError, match="starts nowhere: expected paper, any or tight"):
        rodcarry.parallel_env(starts="nowhere")


def test_pose_and_preset_options():
    env = rodcarry.parallel_env()
    obs, infos = env.reset(options={"pose": (1.0, 2.0, 0.5, 0.1, 0.2)})
    assert infos["robot_1"]["start"] == (1.0, 2.0, 0.5, 0.1, 0.2)
    obs, infos = env.reset(options={"pose": "1,2,90deg"})
    assert infos["robot_1"]["start"][2] == pytest.approx(math.pi / 2)
    # Three numbers: the headings perpendicular to the rod, as a preset's.
    _, infos = env.reset(options={"pose": (0, 0, 0)})
    assert infos["robot_1"]["start"][3:] == pytest.approx((math.pi / 2, math.pi / 2))
    cases = rodcarry.presets()
    assert len(cases) == 9
    _, by_name = env.reset(options={"preset": cases[2][0]})
    _, by_index = env.reset(options={"preset": 3})
    _, as_pose = env.reset(options={"pose": cases[2][0]})  # a case's name as the pose
    assert by_name["robot_1"]["start"] == by_index["robot_1"]["start"] == cases[2][1]
    assert as_pose["robot_1"]["start"] == cases[2][1]


def test_bad_starts_and_options_raise():
    env = rodcarry.parallel_env()
    env.reset(seed=1)
    before = env.state()
    with pytest.raises(ValueError, match=r"start \(4\.9.*robot"):
        env.reset(options={"pose": (4.9, 0.0, 0.0)})  # robot 1 in the east wall
    np.testing.assert_array_equal(env.state(), before)  # the env as it was
    with pytest.raises(ValueError, match="reset option 'speed' is not known: accepted pose"):
        env.reset(options={"speed": 2})
    with pytest.raises(ValueError, match="reset option pose north: 'north' is not a number"):
        env.reset(options={"pose": "north"})
    with pytest.raises(ValueError, match="reset option pose .*expected \\(x, y, phi\\)"):
        env.reset(options={"pose": (1, 2)})
    with pytest.raises(ValueError, match="reset option pose .*expected"):
        env.reset(options={"pose": (1, float("nan"), 0)})
    with pytest.raises(ValueError, match="preset 'nowhere' is not in .*cases.toml"):
        env.reset(options={"preset": "nowhere"})
    with pytest.raises(ValueError, match=r"preset 10: expected a name or an index in \[1, 9\]"):
        env.reset(options={"preset": 10})
    with pytest.raises(ValueError, match="seed -1: expected an integer in"):
        env.reset(seed=-1)
    with pytest.raises(TypeError, match="seed 1.5"):
        env.reset(seed=1.5)


def test_bad_actions_raise_and_leave_the_env_as_it_was():
    env = rodcarry.parallel_env()
    with pytest.raises(RuntimeError, match="before reset"):
        env.step({"robot_1": 0, "robot_2": 0})
    env.reset(seed=4)
    state = env.state()
    for bad, pattern in [
        ({"robot_1": 4, "robot_2": 0}, "action 4 of robot_1: expected an integer 0, 1, 2 or 3"),
        ({"robot_1": 0, "robot_2": -1}, "action -1 of robot_2"),
        ({"robot_1": 1.0, "robot_2": 0}, "action 1.0 of robot_1"),
        ({"robot_1": True, "robot_2": 0}, "action True of robot_1"),
        ({"robot_1": "0", "robot_2": 0}, "action '0' of robot_1"),
        ({"robot_1": 0}, "no entry for robot_2"),
        ({"robot_1": 0, "robot_2": 0, "robot_3": 1}, "'robot_3' is not an agent"),
    ]:
        with pytest.raises(ValueError, match=pattern):
            env.step(bad)
    with pytest.raises(TypeError, match="expected a dict"):
        env.step([0, 1])
    np.testing.assert_array_equal(env.state(), state)
    assert env.step({"robot_1": np.int64(2), "robot_2": np.array(3)})[4]["robot_1"]["step"] == 1


def test_bad_construction_raises():
    with pytest.raises(ValueError, match="render_mode 'human': expected None or 'rgb_array'"):
        rodcarry.parallel_env(render_mode="human")
    with pytest.raises(ValueError, match="task.horizon"):
        rodcarry.parallel_env(set={"task.horizon": -3})
    with pytest.raises(ValueError, match="task.nothing"):
        rodcarry.parallel_env(set={"task.nothing": 1})
    with pytest.raises(ValueError, match="/no/such.toml"):
        rodcarry.parallel_env(config="/no/such.toml")


def test_render_rgb_array():
    env = rodcarry.parallel_env(render_mode="rgb_array", render_size=(256, 320))
    env.reset(options={"preset": 1})
    for _ in range(10):
        env.step({"robot_1": 0, "robot_2": 0})
    img = env.render()
    assert img.shape == (320, 256, 3) and img.dtype == np.uint8
    # The robots' colours are in it (robot 1 blue, robot 2 orange), and the walls.
    flat = img.reshape(-1, 3).astype(int)
    assert np.any(np.all(np.abs(flat - [38, 110, 220]) < 30, axis=1))
    assert np.any(np.all(np.abs(flat - [232, 118, 28]) < 30, axis=1))
    assert np.any(np.all(np.abs(flat - [72, 74, 86]) < 10, axis=1))
    assert env.trajectory.shape == (11, 3, 3)
    env.close()
    with pytest.raises(RuntimeError, match="render_mode None"):
        rodcarry.parallel_env().render()


def test_pickle_and_copy_continue_the_same_episode():
    env = rodcarry.parallel_env(set={"task.horizon": 300})
    env.reset(seed=21)
    rng = np.random.default_rng(0)
    for _ in range(40):
        env.step({a: int(rng.integers(4)) for a in env.agents})
    twins = [pickle.loads(pickle.dumps(env)), copy.deepcopy(env), copy.copy(env)]
    for twin in twins:
        assert twin.agents == env.agents and twin.horizon == 300
        np.testing.assert_array_equal(twin.state(), env.state())
    actions = [{a: int(rng.integers(4)) for a in AGENTS} for _ in range(30)]
    runs = []
    for e in [env] + twins:
        states = []
        for act in actions:
            if not e.agents:
                break
            obs, *_ = e.step(act)
            states.append(obs["robot_2"])
        runs.append(np.stack(states))
    for r in runs[1:]:
        np.testing.assert_array_equal(r, runs[0])
    # The copies are independent, and go on drawing the same starts.
    a, b = twins[0], twins[1]
    np.testing.assert_array_equal(a.reset()[0]["robot_1"], b.reset()[0]["robot_1"])
    a.step({"robot_1": 0, "robot_2": 0})
    assert b.state().tolist() != a.state().tolist()
    fresh = pickle.loads(pickle.dumps(rodcarry.parallel_env()))
    assert fresh.agents == []
    fresh.reset(seed=1)


def test_fallback_spaces_behave_as_gymnasiums():
    from rodcarry import spaces
    box = spaces.FallbackBox(-1.0, 2.0, shape=(3,), dtype=np.float32, seed=4)
    assert box.shape == (3,) and box.dtype == np.float32
    for _ in range(50):
        s = box.sample()
        assert s.dtype == np.float32 and box.contains(s)
    assert box.contains([0.0, 1.0, 2.0]) and not box.contains([0.0, 1.0, 2.5])
    assert not box.contains(np.zeros(4, np.float32)) and not box.contains("abc")
    unbounded = spaces.FallbackBox(-np.inf, np.inf, shape=(18,))
    assert np.all(np.isfinite(unbounded.sample()))
    d = spaces.FallbackDiscrete(4, seed=1)
    assert d.n == 4 and d.shape == () and {int(d.sample()) for _ in range(200)} == {0, 1, 2, 3}
    assert d.contains(np.int32(3)) and not d.contains(4) and not d.contains(1.0)
    assert not d.contains(True)
    md = spaces.FallbackMultiDiscrete(np.full((5, 2), 4), seed=2)
    assert md.shape == (5, 2) and md.contains(md.sample()) and not md.contains(np.full((5, 2), 4))
    a, b = spaces.FallbackDiscrete(4, seed=9), spaces.FallbackDiscrete(4, seed=9)
    assert [a.sample() for _ in range(10)] == [b.sample() for _ in range(10)]
    assert rodcarry.GYMNASIUM == (spaces.Box is not spaces.FallbackBox)
