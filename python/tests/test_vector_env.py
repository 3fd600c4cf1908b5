"""VectorEnv: shapes and dtypes, auto-reset with the final observation,
per-env seeding, bad input and pickling."""
import copy
import pickle

import numpy as np
import pytest

import rodcarry


def rollout(vec, seed, steps):
    rng = np.random.default_rng(seed)
    obs, _ = vec.reset(seed=seed)
    out = [obs]
    for _ in range(steps):
        obs, rew, term, trunc, infos = vec.step(rng.integers(0, 4, (vec.num_envs, 2)))
        out.append(obs)
    return np.stack(out)


def test_shapes_and_dtypes():
    vec = rodcarry.VectorEnv(6)
    obs, infos = vec.reset(seed=1)
    assert obs.shape == (6, 2, 18) and obs.dtype == np.float32
    assert infos["episode_step"].tolist() == [0] * 6
    obs, rew, term, trunc, infos = vec.step(np.zeros((6, 2), dtype=np.int64))
    assert obs.shape == (6, 2, 18) and obs.dtype == np.float32
    assert rew.shape == (6, 2) and rew.dtype == np.float32
    assert term.shape == trunc.shape == (6,) and term.dtype == trunc.dtype == np.bool_
    assert infos["final_observation"].shape == (6, 2, 18)
    assert infos["_final_observation"].dtype == np.bool_
    assert infos["episode_step"].tolist() == [1] * 6
    assert vec.observation_space.shape == (6, 2, 18)
    assert vec.single_observation_space.shape == (2, 18)
    assert vec.action_space.shape == (6, 2)
    assert vec.action_space.contains(vec.action_space.sample())
    # Robot 2's observation is robot 1's with self and teammate swapped.
    np.testing.assert_array_equal(obs[:, 0, :6], obs[:, 1, 12:])


def test_auto_reset_keeps_the_final_observation():
    vec = rodcarry.VectorEnv(8, set={"task.horizon": 12}, starts="any")
    obs, _ = vec.reset(seed=3)
    ended = 0
    rng = np.random.default_rng(1)
    for t in range(1, 40):
        prev = obs
        obs, rew, term, trunc, infos = vec.step(rng.integers(0, 4, (8, 2)))
        done = term | trunc
        np.testing.assert_array_equal(infos["_final_observation"], done)
        assert not np.any(term & trunc)
        # Truncation comes exactly at the horizon.
        assert np.all(infos["episode_step"][trunc] == 12)
        np.testing.assert_array_equal(infos["outcome"][trunc], rodcarry.OUTCOMES.index("timeout"))
        np.testing.assert_array_equal(infos["final_observation"][~done], obs[~done])
        if done.any():
            ended += int(done.sum())
            # A fresh start: zero velocities, unlike the final observation.
            assert np.all(obs[done][:, :, 3:6] == 0)
            assert not np.array_equal(infos["final_observation"][done], obs[done])
        assert np.all(rew[:, 0] == rew[:, 1])
        np.testing.assert_array_equal(infos["episode_step"] <= 12, True)
        del prev
    assert ended >= 16


def test_seeding_per_env():
    a = rollout(rodcarry.VectorEnv(5), seed=9, steps=50)
    b = rollout(rodcarry.VectorEnv(5), seed=9, steps=50)
    np.testing.assert_array_equal(a, b)
    c = rollout(rodcarry.VectorEnv(5), seed=10, steps=1)
    assert not np.array_equal(a[0], c[0])
    # Each env has its own stream: env e of a bigger vector starts the same.
    d = rodcarry.VectorEnv(7).reset(seed=9)[0]
    np.testing.assert_array_equal(d[:5], a[0])
    assert len({tuple(row) for row in a[0][:, 0, :3].tolist()}) == 5


def test_bad_input_raises():
    vec = rodcarry.VectorEnv(3)
    with pytest.raises(RuntimeError, match="before reset"):
        vec.step(np.zeros((3, 2), dtype=int))
    vec.reset(seed=1)
    before = vec._core.obs()
    with pytest.raises(ValueError, match=r"shape \(3,\): expected \(3, 2\)"):
        vec.step(np.zeros(3, dtype=int))
    with pytest.raises(ValueError, match="dtype float64: expected integers"):
        vec.step(np.zeros((3, 2)))
    bad = np.zeros((3, 2), dtype=int)
    bad[2, 1] = 7
    with pytest.raises(ValueError, match=r"actions\[2, 1\] = 7: expected an integer 0, 1, 2 or 3"):
        vec.step(bad)
    bad[2, 1] = 2**40
    with pytest.raises(ValueError, match=r"actions\[2, 1\]"):
        vec.step(bad)
    np.testing.assert_array_equal(vec._core.obs(), before)
    with pytest.raises(ValueError, match=r"num_envs 0: expected an integer in \[1, 65536\]"):
        rodcarry.VectorEnv(0)
    with pytest.raises(ValueError, match="starts sideways: expected paper, any or tight"):
        rodcarry.VectorEnv(2, starts="sideways")
    with pytest.raises(ValueError, match="options"):
        vec.reset(seed=1, options={"pose": (0, 0, 0)})


def test_pickle_and_copy():
    vec = rodcarry.VectorEnv(4, set={"task.horizon": 30})
    vec.reset(seed=5)
    rng = np.random.default_rng(2)
    for _ in range(45):  # past an auto-reset
        vec.step(rng.integers(0, 4, (4, 2)))
    twins = [pickle.loads(pickle.dumps(vec)), copy.deepcopy(vec), copy.copy(vec)]
    actions = rng.integers(0, 4, (60, 4, 2))
    outs = []
    for v in [vec] + twins:
        assert v.horizon == 30 and v.num_envs == 4
        outs.append(np.stack([v.step(a)[0] for a in actions]))
    for o in outs[1:]:
        np.testing.assert_array_equal(o, outs[0])


def test_door_side_starts():
    obs, _ = rodcarry.VectorEnv(64, door_starts=1.0, door_start_depth=2.0).reset(seed=4)
    rod_y = obs[:, 0, 7]
    assert np.all(rod_y <= -5.0 + 2.0 + 1e-6)
    obs, _ = rodcarry.VectorEnv(64, door_starts=0.5, door_start_depth=2.0).reset(seed=4)
    near = int(np.sum(obs[:, 0, 7] <= -3.0))
    assert 20 <= near < 64
    # Without the share, the same starts as a VectorEnv that never had the option.
    a = rodcarry.VectorEnv(4, door_starts=0.0).reset(seed=8)[0]
    b = rodcarry.VectorEnv(4).reset(seed=8)[0]
    np.testing.assert_array_equal(a, b)
    with pytest.raises(ValueError, match=r"door_starts 1.5: expected a number in \[0, 1\]"):
        rodcarry.VectorEnv(2, door_starts=1.5)
