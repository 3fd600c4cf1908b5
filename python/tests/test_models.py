"""Models, evaluate() against `rodcarry eval --json`, Python policies, runs,
and torch imported in the same process."""
import os
import pickle
import signal
import subprocess
import sys

import numpy as np
import pytest

import rodcarry
from conftest import HOMOGENEOUS, ROOT, cli_json


def without_seconds(d):
    return {k: v for k, v in d.items() if k != "seconds"}


def test_model_q_values_and_actions(homogeneous):
    m = homogeneous
    assert m.algorithm == "homogeneous" and m.members == 4 and m.controllers == 2
    vec = rodcarry.VectorEnv(16)
    obs, _ = vec.reset(seed=2)
    q = m.q_values(obs)
    assert q.shape == (16, 2, 4) and q.dtype == np.float32
    act = m.act(obs)
    assert act.shape == (16, 2) and act.dtype == np.int64
    np.testing.assert_array_equal(act, q.argmax(axis=2))
    np.testing.assert_array_equal(m(obs[3]), act[3])
    assert m.q_values(obs[3]).shape == (2, 4)
    np.testing.assert_allclose(m.max_q(obs), q.max(axis=2), rtol=1e-5)
    env = rodcarry.parallel_env()
    o, _ = env.reset(seed=1)
    a = m.act(o)
    assert set(a) == {"robot_1", "robot_2"} and all(isinstance(v, int) for v in a.values())
    with pytest.raises(ValueError, match=r"shape \(3, 18\): expected \(2, 18\), \(N, 2, 18\)"):
        m.act(np.zeros((3, 18)))
    with pytest.raises(ValueError, match="no entry for robot_2"):
        m.act({"robot_1": o["robot_1"]})


def test_model_pickles_by_its_files(homogeneous):
    m2 = pickle.loads(pickle.dumps(homogeneous))
    obs = rodcarry.VectorEnv(4).reset(seed=3)[0]
    np.testing.assert_array_equal(m2.q_values(obs), homogeneous.q_values(obs))


def test_bad_model_paths_raise():
    with pytest.raises(ValueError, match="/no/such/model"):
        rodcarry.load_model("/no/such/model")
    with pytest.raises(TypeError, match="expected a model or run directory"):
        rodcarry.load_model(3)


def test_evaluate_equals_the_cli(cli, homogeneous):
    args = ["--trials", "50", "--seed", "7", "--starts", "any"]
    want = cli_json("eval", "--model", HOMOGENEOUS, *args)
    got = rodcarry.evaluate(HOMOGENEOUS, trials=50, seed=7, starts="any")
    assert without_seconds(got) == without_seconds(want)
    assert list(got) == list(want)  # the same keys in the same order
    assert got["outcomes"]["success"] > 40
    # A loaded Model, and the same figures with 1 thread.
    got = rodcarry.evaluate(homogeneous, trials=50, seed=7, starts="any", threads=1)
    assert without_seconds(got) == without_seconds(want)


def test_evaluate_perturbed_pose_and_random_equal_the_cli(cli):
    want = cli_json("eval", "--model", HOMOGENEOUS, "--trials", "20", "--seed", "3",
                    "--state-noise", "0.05", "--action-random", "0.1")
    got = rodcarry.evaluate(HOMOGENEOUS, trials=20, seed=3, state_noise=0.05, action_random=0.1)
    assert without_seconds(got) == without_seconds(want)
    want = cli_json("eval", "--model", HOMOGENEOUS, "--pose", "1,2,0.3")
    got = rodcarry.evaluate(HOMOGENEOUS, pose="1,2,0.3")
    assert without_seconds(got) == without_seconds(want)
    want = cli_json("eval", "--policy", "random", "--trials", "30", "--seed", "2", "--starts",
                    "tight")
    got = rodcarry.evaluate("random", trials=30, seed=2, starts="tight")
    assert without_seconds(got) == without_seconds(want)
    cases = os.path.join(ROOT, "assets", "presets", "cases.toml")
    want = cli_json("eval", "--model", HOMOGENEOUS, "--presets", cases)
    got = rodcarry.evaluate(HOMOGENEOUS, presets=cases)
    assert without_seconds(got) == without_seconds(want)
    assert len(got["cases"]) == 9


def test_a_python_function_as_a_policy(homogeneous):
    calls = []

    def greedy(obs):
        calls.append(obs.shape)
        return homogeneous.act(obs)

    got = rodcarry.evaluate(greedy, trials=40, seed=7, starts="any")
    want = rodcarry.evaluate(homogeneous, trials=40, seed=7, starts="any")
    assert got["outcomes"] == want["outcomes"]
    assert got["mean_steps_success"] == want["mean_steps_success"]
    assert got["model"] == "python function test_a_python_function_as_a_policy.<locals>.greedy"
    assert "delta_q" not in got and calls[0] == (40, 2, 18)

    with pytest.raises(ValueError, match=r"returned an array of shape \(3\)"):
        rodcarry.evaluate(lambda o: np.zeros(3, dtype=int), trials=3)
    with pytest.raises(ValueError, match="returned action 5"):
        rodcarry.evaluate(lambda o: np.full((len(o), 2), 5), trials=3)
    with pytest.raises(ValueError, match="returned"):
        rodcarry.evaluate(lambda o: np.zeros((len(o), 2)), trials=3)

    def broken(obs):
        raise KeyError("my bug")

    with pytest.raises(KeyError, match="my bug"):
        rodcarry.evaluate(broken, trials=3)


def test_evaluate_bad_input_raises(tmp_path):
    for kwargs, pattern in [
        ({"trials": 0}, r"trials 0: expected an integer in \[1, 10000000\]"),
        ({"starts": "far"}, "starts far: expected paper, any or tight"),
        ({"seed": -2}, "seed -2"),
        ({"state_noise": -1}, r"state_noise -1: expected a number in \[0, 10\]"),
        ({"pose": (4.9, 0, 0)}, "start"),
        ({"pose": "1,2,0", "presets": "x.toml"}, "presets or pose"),
        ({"failures": str(tmp_path / "f.txt")}, "failures .*expected a .toml file"),
    ]:
        with pytest.raises(ValueError, match=pattern):
            rodcarry.evaluate("random", **kwargs)
    with pytest.raises(TypeError, match="policy 3"):
        rodcarry.evaluate(3)
    with pytest.raises(ValueError, match="model /no/such/dir: no such file or directory"):
        rodcarry.evaluate("/no/such/dir")


def test_failures_file(tmp_path):
    f = tmp_path / "failed.toml"
    got = rodcarry.evaluate("random", trials=5, seed=1, failures=f)
    failed = 5 - got["outcomes"]["success"]
    # as eval --json: how many starts failed, and how many the file holds
    assert got["failures"] == {"file": str(f), "count": failed, "written": failed}
    assert len(rodcarry.presets(f)) == got["failures"]["count"]


def test_read_run():
    run = rodcarry.read_run(HOMOGENEOUS)
    p = run["progress"]
    n = len(p["episode"])
    assert n > 1000
    assert all(len(col) == n for col in p.values())
    assert p["episode"].dtype == np.int64 and p["return"].dtype == np.float64
    assert np.all(np.diff(p["episode"]) == 1)
    assert set(np.unique(p["success"])) <= {0, 1}
    # its run.json: one training (no members' seeds), and when its validation read 0.90 and 0.95
    assert run["run"]["algo"] == "homogeneous" and run["run"]["seed"] == 1
    assert "member_seeds" not in run["run"]
    assert [t["level"] for t in run["run"]["time_to_policy"]] == [0.9, 0.95]
    assert run["config"]["train"]["algo"] == "homogeneous"
    assert run["models"]["final"].endswith("final")
    assert len(run["models"]["checkpoints"]) >= 1
    central = rodcarry.read_run(os.path.join(ROOT, "assets", "models", "centralized"))
    assert central["run"]["algo"] == "centralized" and central["run"]["seed"] == 1
    assert central["config"]["train"]["members"] == 1 and central["config"]["train"]["ensemble"] == 2
    assert np.all(np.isnan(central["progress"]["delta_q"]))  # no ΔQ without two robots
    with pytest.raises(ValueError, match="not a run directory"):
        rodcarry.read_run(os.path.join(ROOT, "assets", "presets"))
    with pytest.raises(ValueError, match="not a directory"):
        rodcarry.read_run("/no/such/run")


@pytest.mark.parametrize("first,second", [("torch", "rodcarry"), ("rodcarry", "torch")])
def test_torch_and_rodcarry_in_one_process(first, second):
    code = (f"import {first}, {second}; import torch; "
            "m = rodcarry.load_model(%r); "
            "o = rodcarry.VectorEnv(2).reset(seed=1)[0]; "
            "q = m.q_values(o); "
            "net = torch.nn.Linear(18, 4); print(net(torch.from_numpy(o[:, 0])).shape, q.shape)"
            % HOMOGENEOUS)
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120,
                       check=False)
    assert p.returncode == 0, p.stderr
    assert "torch.Size([2, 4]) (2, 2, 4)" in p.stdout


def test_ctrl_c_stops_an_evaluation():
    # 200,000 trials take an hour or more: only the interrupt ends it in time.
    code = ("import sys, rodcarry; m = rodcarry.load_model(%r); print('started', flush=True); "
            "rodcarry.evaluate(m, trials=200_000, seed=1)" % HOMOGENEOUS)
    p = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True)
    try:
        assert p.stdout.readline().strip() == "started"
        p.send_signal(signal.SIGINT)
        _, err = p.communicate(timeout=60)
    finally:
        p.kill()
    assert p.returncode != 0 and "KeyboardInterrupt" in err, err
