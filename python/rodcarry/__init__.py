"""rodcarry from Python: the rod-carrying task as a PettingZoo-style parallel
environment, N of them vectorised in C++, the trained models as policies, the
evaluation protocol of ``rodcarry eval`` and the run directories.

    import rodcarry
    env = rodcarry.parallel_env()
    observations, infos = env.reset(seed=1)

The API is described in docs/python.md.
"""

import copy
import json
import math
import numbers
import os
import secrets
import tomllib
from collections.abc import Mapping

import numpy as np

from . import _rodcarry
from ._rodcarry import InputError
from .spaces import GYMNASIUM, Box, Discrete, MultiDiscrete

__all__ = [
    "AGENTS", "ACTIONS", "OUTCOMES", "InputError", "ParallelEnv", "parallel_env", "VectorEnv",
    "Model", "load_model", "evaluate", "read_run", "presets", "shipped_model", "config_toml",
    "potential", "save_png", "GYMNASIUM",
]
__version__ = "0.1.0"

#: The agents, in the order of every array's robot axis.
AGENTS = ("robot_1", "robot_2")
#: The four actions of each robot, by index.
ACTIONS = ("forward-left", "forward-right", "backward-left", "backward-right")
#: Outcome codes of VectorEnv's infos["outcome"], by value.
OUTCOMES = ("running", "success", "wall", "timeout")
OBS_SIZE = _rodcarry.OBS_SIZE
_START_KEYS = ("pose", "preset", "presets")
_MAX_SEED = 2**64 - 1


# ---------------------------------------------------------------- argument checks

def _config_args(config, set):
    """(path, ["key=value", ...]) for the C++ side."""
    if config is None:
        path = ""
    elif isinstance(config, (str, os.PathLike)):
        path = os.fspath(config)
        if not path:
            raise ValueError("config '': expected the path of a TOML config file, or None")
    else:
        raise TypeError(f"config {config!r}: expected the path of a TOML config file, or None")
    sets = []
    if set is None:
        pass
    elif isinstance(set, Mapping):
        for key, value in set.items():
            if not isinstance(key, str):
                raise TypeError(f"set key {key!r}: expected a config key such as 'task.horizon'")
            if isinstance(value, bool):
                text = "true" if value else "false"
            elif isinstance(value, (numbers.Integral, numbers.Real, str)):
                text = str(value)
            else:
                raise TypeError(f"set {key}={value!r}: expected a number, a bool or a name")
            sets.append(f"{key}={text}")
    elif isinstance(set, (list, tuple)) and all(isinstance(s, str) for s in set):
        sets = list(set)
    else:
        raise TypeError(f"set {set!r}: expected a dict {{'task.horizon': 500}} or 'key=value' strings")
    return path, sets


def _seed(seed, what="seed"):
    if seed is None:
        return None
    if isinstance(seed, (bool, np.bool_)) or not isinstance(seed, (int, np.integer)):
        raise TypeError(f"{what} {seed!r}: expected an integer in [0, 2**64 - 1] or None")
    if not 0 <= int(seed) <= _MAX_SEED:
        raise ValueError(f"{what} {seed}: expected an integer in [0, 2**64 - 1] or None")
    return int(seed)


def _real(value, what, lo, hi):
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Real) \
            or not math.isfinite(value) or not lo <= value <= hi:
        raise ValueError(f"{what} {value!r}: expected a number in [{lo}, {hi}]")
    return float(value)


def _integer(value, what, lo, hi):
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)) \
            or not lo <= int(value) <= hi:
        raise ValueError(f"{what} {value!r}: expected an integer in [{lo}, {hi}]")
    return int(value)


def _pose(pose, what="pose"):
    """A 5-tuple start from (x, y, phi), (x, y, phi, th1, th2) or "x,y,phi[,th1,th2]"."""
    if isinstance(pose, str):
        try:
            return tuple(_rodcarry.parse_pose(pose))
        except InputError as e:
            text = str(e)
            if text.startswith("--pose "):
                text = text[len("--pose "):]
            raise InputError(f"{what} {text}") from None
    try:
        values = list(pose)
    except TypeError:
        values = None
    if values is None or len(values) not in (3, 5) or not all(
            isinstance(v, numbers.Real) and not isinstance(v, (bool, np.bool_))
            and math.isfinite(v) for v in values):
        raise ValueError(
            f"{what} {pose!r}: expected (x, y, phi) or (x, y, phi, theta1, theta2) in metres and "
            "radians, or the text 'x,y,phi[,th1,th2]'")
    values = [float(v) for v in values]
    if len(values) == 3:
        return tuple(_rodcarry.perpendicular_start(*values))
    return tuple(values)


def _cases_file():
    return _rodcarry.asset_path("presets/cases.toml")


def presets(path=None, config=None, set=None):
    """The named starts of a presets file (default: the 9 shipped cases), as
    a list of (name, (x, y, phi, theta1, theta2))."""
    cpath, sets = _config_args(config, set)
    file = _cases_file() if path is None else os.fspath(path)
    return [(name, tuple(pose)) for name, pose in _rodcarry.load_presets(file, cpath, sets)]


def shipped_model(algorithm="homogeneous"):
    """The path of a learner's default shipped model (assets/models/index.toml)."""
    return _rodcarry.shipped_model(algorithm)


def config_toml(config=None, set=None):
    """The fully resolved config as TOML text (every key with its comment)."""
    return _rodcarry.config_toml(*_config_args(config, set))


def potential(obs, scale=1.0, config=None, set=None):
    """The team potential -scale (d1 + d2) of observations, d a robot's
    distance to go out through the doorway (the shaping the C++ learners use
    with scale train.shaping): a float for one (2, 18) or (18,) observation,
    an (N,) array for (N, 2, 18)."""
    a = np.asarray(obs, dtype=np.float32)
    single = a.ndim < 3
    if a.shape == (OBS_SIZE,):
        a = np.concatenate([a, a]).reshape(2, OBS_SIZE)
    if a.ndim == 2:
        a = a[None]
    if a.ndim != 3 or a.shape[1:] != (2, OBS_SIZE):
        raise ValueError(f"observations of shape {np.shape(obs)}: expected (18,), (2, 18) or "
                         "(N, 2, 18)")
    out = _rodcarry.team_potential(np.ascontiguousarray(a), a.shape[0],
                                   _real(scale, "scale", 0, 1e6), *_config_args(config, set))
    return float(out[0]) if single else out


def save_png(path, image):
    """Writes an H x W x 3 uint8 image (render()'s) as a PNG, atomically."""
    a = np.asarray(image)
    if a.dtype != np.uint8 or a.ndim != 3 or a.shape[2] != 3:
        raise ValueError(f"save_png: an image of shape {a.shape} and dtype {a.dtype}: expected "
                         "H x W x 3 uint8")
    _rodcarry.write_png(os.fspath(path), np.ascontiguousarray(a))


def _obs_space(shape):
    return Box(-np.inf, np.inf, shape=shape, dtype=np.float32)


def _action_value(value, agent):
    if not isinstance(value, (bool, np.bool_)):
        if isinstance(value, (int, np.integer)) and 0 <= value < 4:
            return int(value)
        if isinstance(value, np.ndarray) and value.shape == () and value.dtype.kind in "iu" \
                and 0 <= value < 4:
            return int(value)
    raise ValueError(f"action {value!r} of {agent}: expected an integer 0, 1, 2 or 3 "
                     f"({', '.join(ACTIONS)})")


# ---------------------------------------------------------------- the parallel env

class ParallelEnv:
    """The task with PettingZoo's parallel conventions: two agents, robot_1
    and robot_2, acting at once; dicts by agent in and out."""

    metadata = {"name": "rodcarry_v0", "render_modes": ["rgb_array"], "render_fps": 20,
                "is_parallelizable": True}

    def __init__(self, config=None, set=None, starts="any", render_mode=None,
                 render_size=(512, 672)):
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"render_mode {render_mode!r}: expected None or 'rgb_array'")
        if not isinstance(starts, str):
            raise TypeError(f"starts {starts!r}: expected paper, any or tight")
        try:
            w, h = render_size
            w = _integer(w, "render_size width", 64, 8192)
            h = _integer(h, "render_size height", 64, 8192)
        except (TypeError, ValueError):
            raise ValueError(f"render_size {render_size!r}: expected (width, height) in pixels, "
                             "each in [64, 8192]") from None
        path, sets = _config_args(config, set)
        self._core = _rodcarry.CoreEnv(path, sets, starts, w, h)
        self._init_fields(render_mode, starts)
        self.agents = []

    def _init_fields(self, render_mode, starts):
        self.render_mode = render_mode
        self.starts = starts
        self.possible_agents = list(AGENTS)
        self.horizon = self._core.horizon
        self.max_cycles = self.horizon
        self.observation_spaces = {a: _obs_space((OBS_SIZE,)) for a in AGENTS}
        self.action_spaces = {a: Discrete(4) for a in AGENTS}
        self.state_space = _obs_space((OBS_SIZE,))

    @property
    def num_agents(self):
        return len(self.agents)

    @property
    def max_num_agents(self):
        return len(self.possible_agents)

    @property
    def unwrapped(self):
        return self

    def _agent(self, agent):
        if agent not in AGENTS:
            raise ValueError(f"agent {agent!r}: expected robot_1 or robot_2")
        return agent

    def observation_space(self, agent):
        return self.observation_spaces[self._agent(agent)]

    def action_space(self, agent):
        return self.action_spaces[self._agent(agent)]

    def reset(self, seed=None, options=None):
        """A new episode: a start drawn from `starts` (the stream reseeded when
        `seed` is given), or options={"pose": (x, y, phi[, th1, th2])} /
        {"preset": name or 1-based index[, "presets": file]}."""
        seed = _seed(seed)
        pose = None
        if options is not None:
            if not isinstance(options, Mapping):
                raise TypeError(f"options {options!r}: expected None or a dict with keys "
                                f"{', '.join(_START_KEYS)}")
            for key in options:
                if key not in _START_KEYS:
                    raise ValueError(f"reset option {key!r} is not known: accepted "
                                     f"{', '.join(_START_KEYS)}")
            if "pose" in options and "preset" in options:
                raise ValueError("reset options pose and preset: give one of them")
            if "presets" in options and "preset" not in options:
                raise ValueError("reset option presets names a file for preset: give preset too")
            if "pose" in options:
                value = options["pose"]
                names = [n for n, _ in self._core.load_presets(_cases_file())] \
                    if isinstance(value, str) else []
                if value in names:  # a shipped case's name
                    pose = _preset_pose(value, None, self._core)
                else:
                    pose = _pose(value, "reset option pose")
            elif "preset" in options:
                pose = _preset_pose(options["preset"], options.get("presets"), self._core)
        if pose is None:
            out = self._core.reset_drawn(seed)
        else:
            out = self._core.reset_at(pose, seed)
        self.agents = list(AGENTS)
        return out

    def step(self, actions):
        """One step of both robots: actions = {"robot_1": a1, "robot_2": a2}."""
        if not isinstance(actions, Mapping):
            raise TypeError(f"actions {actions!r}: expected a dict "
                            "{'robot_1': action, 'robot_2': action}")
        if not self.agents:
            if not self._core.started:
                raise RuntimeError("step() before reset(): call reset() first")
            raise RuntimeError("step() after the episode ended (agents is empty): "
                               "call reset() to start another")
        for key in actions:
            if key not in AGENTS:
                raise ValueError(f"actions key {key!r} is not an agent: accepted robot_1, robot_2")
        try:
            a1, a2 = actions["robot_1"], actions["robot_2"]
        except KeyError as e:
            raise ValueError(f"actions has no entry for {e.args[0]}: give one action for each "
                             "of robot_1, robot_2") from None
        out = self._core.step(_action_value(a1, "robot_1"), _action_value(a2, "robot_2"))
        if self._core.done:
            self.agents = []
        return out

    def state(self):
        """The centralized view: robot 1's observation (itself, the rod, its
        teammate), which the centralized learner acts on."""
        return self._core.state()

    def render(self):
        """The scene as an H x W x 3 uint8 array (render_mode="rgb_array")."""
        if self.render_mode != "rgb_array":
            raise RuntimeError(f"render() with render_mode {self.render_mode!r}: create the env "
                               "with render_mode='rgb_array'")
        return self._core.render()

    def close(self):
        self._core.close()

    @property
    def trajectory(self):
        """The episode so far: steps+1 x 3 x 3 (robot 1, robot 2, rod; x, y, angle)."""
        return self._core.trajectory

    def __getstate__(self):
        return {"core": self._core, "render_mode": self.render_mode, "starts": self.starts,
                "agents": list(self.agents)}

    def __setstate__(self, state):
        self._core = state["core"]
        self._init_fields(state["render_mode"], state["starts"])
        self.agents = list(state["agents"])

    def __copy__(self):
        # A copy that shared the simulator would step with the original:
        # copy.copy gives an independent env, as deepcopy does.
        return copy.deepcopy(self)

    def __repr__(self):
        return f"rodcarry.ParallelEnv(starts={self.starts!r}, step {self._core.steps})"


def _preset_pose(preset, file, core):
    """The start of a preset by name or 1-based index."""
    if file is None:
        file = _cases_file()
    entries = core.load_presets(os.fspath(file))
    names = [name for name, _ in entries]
    if isinstance(preset, (int, np.integer)) and not isinstance(preset, (bool, np.bool_)):
        if 1 <= preset <= len(entries):
            return tuple(entries[int(preset) - 1][1])
        raise ValueError(f"preset {preset}: expected a name or an index in [1, {len(entries)}] "
                         f"of {file}")
    for name, pose in entries:
        if name == preset:
            return tuple(pose)
    raise ValueError(f"preset {preset!r} is not in {file}: accepted an index in "
                     f"[1, {len(entries)}] or one of: " + "; ".join(names))


def parallel_env(config=None, set=None, starts="any", render_mode=None, render_size=(512, 672)):
    """The rod-carrying task as a PettingZoo-style parallel environment.

    config: a TOML config file (docs/config.md) or None for the defaults;
    set: overrides, {"task.horizon": 500} or ["task.horizon=500"];
    starts: the distribution of reset()'s random starts, paper | any | tight;
    render_mode: None or "rgb_array" (render() through OSMesa).
    """
    return ParallelEnv(config=config, set=set, starts=starts, render_mode=render_mode,
                       render_size=render_size)


# ---------------------------------------------------------------- the vector env

class VectorEnv:
    """num_envs environments stepped together in C++ (the GIL released),
    auto-resetting; numpy arrays in and out, robot 1 then robot 2 on axis 1.
    door_starts: the share of starts drawn with the rod centre within
    door_start_depth metres of the south wall (the learners' door-side
    starts, train.door_starts)."""

    metadata = {"render_modes": [], "autoreset_mode": "same-step"}

    def __init__(self, num_envs, config=None, set=None, starts="any", seed=None,
                 door_starts=0.0, door_start_depth=3.0):
        self.num_envs = _integer(num_envs, "num_envs", 1, 65536)
        if not isinstance(starts, str):
            raise TypeError(f"starts {starts!r}: expected paper, any or tight")
        path, sets = _config_args(config, set)
        seed = _seed(seed)
        door = _real(door_starts, "door_starts", 0, 1)
        depth = _real(door_start_depth, "door_start_depth", 0.1, 10)
        self._core = _rodcarry.CoreVec(self.num_envs, path, sets, starts,
                                       secrets.randbits(64) if seed is None else seed, door, depth)
        self._started = False
        self._init_fields(starts, _rodcarry.horizon(path, sets))

    def _init_fields(self, starts, horizon):
        n = self.num_envs
        self.starts = starts
        self.agents = self.possible_agents = list(AGENTS)
        self.horizon = horizon
        self.single_observation_space = _obs_space((2, OBS_SIZE))
        self.single_action_space = MultiDiscrete(np.full(2, 4))
        self.observation_space = _obs_space((n, 2, OBS_SIZE))
        self.action_space = MultiDiscrete(np.full((n, 2), 4))

    def reset(self, seed=None, options=None):
        """New episodes in every env. Env e draws its starts from its own
        stream of `seed` (a random seed when None)."""
        seed = _seed(seed)
        if options:
            raise ValueError(f"VectorEnv.reset options {sorted(options)!r} are not known: "
                             "it accepts none (use parallel_env for a given start)")
        obs = self._core.reset(secrets.randbits(64) if seed is None else seed)
        self._started = True
        return obs, {"episode_step": np.zeros(self.num_envs, dtype=np.int32)}

    def step(self, actions):
        """actions: num_envs x 2 integers in [0, 3]. Returns observations
        (N x 2 x 18 float32), rewards (N x 2 float32), terminations and
        truncations (N bool), infos (arrays; infos["final_observation"] holds
        the last observation of the episodes that just ended, where
        infos["_final_observation"] is set, before their reset)."""
        if not self._started:
            raise RuntimeError("step() before reset(): call reset() first")
        a = np.asarray(actions)
        if a.shape != (self.num_envs, 2):
            raise ValueError(f"actions of shape {a.shape}: expected ({self.num_envs}, 2), one "
                             "action per env and robot")
        if a.dtype.kind not in "iu":
            raise ValueError(f"actions of dtype {a.dtype}: expected integers 0, 1, 2 or 3")
        bad = (a < 0) | (a > 3)
        if bad.any():
            e, r = np.argwhere(bad)[0]
            raise ValueError(f"actions[{e}, {r}] = {a[e, r]}: expected an integer 0, 1, 2 or 3 "
                             f"({', '.join(ACTIONS)})")
        return self._core.step(np.ascontiguousarray(a, dtype=np.int32))

    def close(self):
        pass

    def __getstate__(self):
        return {"core": self._core, "num_envs": self.num_envs, "starts": self.starts,
                "started": self._started, "horizon": self.horizon}

    def __setstate__(self, state):
        self._core = state["core"]
        self.num_envs = state["num_envs"]
        self._started = state["started"]
        self._init_fields(state["starts"], state["horizon"])

    def __copy__(self):
        return copy.deepcopy(self)

    def __repr__(self):
        return f"rodcarry.VectorEnv({self.num_envs}, starts={self.starts!r})"


# ---------------------------------------------------------------- models

def _obs_batch(obs):
    """(array n x 2 x 18 float32, single, dict) from (2, 18), (n, 2, 18) or a dict by agent."""
    if isinstance(obs, Mapping):
        try:
            rows = [np.asarray(obs[a], dtype=np.float32).reshape(OBS_SIZE) for a in AGENTS]
        except KeyError as e:
            raise ValueError(f"observations have no entry for {e.args[0]}: give robot_1 and "
                             "robot_2") from None
        except ValueError:
            raise ValueError("observations by agent: expected 18 numbers for each of robot_1, "
                             "robot_2") from None
        return np.stack(rows)[None], True, True
    a = np.asarray(obs)
    if a.dtype.kind not in "fiu":
        raise ValueError(f"observations of dtype {a.dtype}: expected real numbers")
    if a.shape == (2, OBS_SIZE):
        return np.ascontiguousarray(a[None], dtype=np.float32), True, False
    if a.ndim == 3 and a.shape[1:] == (2, OBS_SIZE) and a.shape[0] > 0:
        return np.ascontiguousarray(a, dtype=np.float32), False, False
    raise ValueError(f"observations of shape {a.shape}: expected (2, 18), (N, 2, 18) or a dict "
                     "by agent")


def _restore_model(paths, fingerprints, config, sets):
    m = Model(_rodcarry.CoreModel(paths, config, sets), paths, config, sets)
    if list(m.fingerprints) != list(fingerprints):
        raise ValueError(f"the model at {', '.join(paths)} changed since it was pickled "
                         "(its files are not the same): load it again with load_model")
    return m


class Model:
    """A trained model as a policy, greedy on its networks (an ensemble on
    its members' mean Q, as in C++). Calling it is act()."""

    def __init__(self, core, paths, config, sets):
        self._core = core
        self._args = (list(paths), config, list(sets))
        self.meta = core.meta
        self.algorithm = self.meta["algorithm"]
        self.members = self.meta["members"]
        self.controllers = core.controllers
        self.paths = list(core.dirs)
        self.fingerprints = list(core.fingerprints)

    def q_values(self, obs):
        """Q of every action on the paper's reward scale: for (N, 2, 18)
        observations an (N, C, A) array (C = 2 robots with A = 4 actions, or one
        centralized controller with 16 joint actions, 4 a1 + a2); (C, A) for
        one (2, 18) observation or a dict by agent."""
        batch, single, _ = _obs_batch(obs)
        q = self._core.q_values(batch, batch.shape[0])
        return q[0] if single else q

    def act(self, obs):
        """The greedy actions: (N, 2) int64 for (N, 2, 18) observations, (2,)
        for one, {"robot_1": a1, "robot_2": a2} for a dict by agent."""
        batch, single, by_agent = _obs_batch(obs)
        actions, _ = self._core.act(batch, batch.shape[0])
        if by_agent:
            return {AGENTS[0]: int(actions[0, 0]), AGENTS[1]: int(actions[0, 1])}
        return actions[0] if single else actions

    def max_q(self, obs):
        """max_a Q of each robot's network (paper scale): (N, 2), or (2,) for one."""
        batch, single, _ = _obs_batch(obs)
        _, q = self._core.act(batch, batch.shape[0])
        return q[0] if single else q

    __call__ = act

    def __reduce__(self):
        # By its files: unpickling loads them again and checks they are the same.
        paths, config, sets = self._args
        return (_restore_model, (paths, self.fingerprints, config, sets))

    def __repr__(self):
        return (f"rodcarry.Model({self.algorithm}, {self.members} member"
                f"{'s' if self.members != 1 else ''}, {', '.join(self.paths)})")


def _paths(path, what):
    if isinstance(path, (str, os.PathLike)):
        return [os.fspath(path)]
    if isinstance(path, (list, tuple)) and path and all(
            isinstance(p, (str, os.PathLike)) for p in path):
        return [os.fspath(p) for p in path]
    raise TypeError(f"{what} {path!r}: expected a model or run directory, or a list of them "
                    "(their ensemble)")


def load_model(path, config=None, set=None):
    """A model directory, a run directory (its final model) or a list of them
    (their ensemble: the members' mean Q decides), as a Model."""
    paths = _paths(path, "load_model")
    cpath, sets = _config_args(config, set)
    return Model(_rodcarry.CoreModel(paths, cpath, sets), paths, cpath, sets)


def evaluate(policy, trials=None, seed=1, starts="paper", state_noise=0.0, action_random=0.0,
             presets=None, pose=None, config=None, set=None, failures=None, threads=0, batch=64):
    """The protocol of `rodcarry eval`, returning the object `eval --json`
    prints, as a dict.

    policy: a Model, a model or run directory (or a list: their ensemble),
    "random", or a Python function taking an (n, 2, 18) float32 array and
    returning (n, 2) integer actions. trials defaults to 1000 (1 with pose,
    one per start with presets); the other arguments are eval's flags.
    """
    cpath, sets = _config_args(config, set)
    if isinstance(policy, Model):
        target = policy
    elif isinstance(policy, str) and policy == "random":
        target = "random"
    elif isinstance(policy, (str, os.PathLike, list, tuple)):
        target = load_model(policy, config=config, set=set)
    elif callable(policy):
        target = policy
    else:
        raise TypeError(f"policy {policy!r}: expected a Model, a model path (or a list of them), "
                        "'random' or a function of observations")
    seed = _seed(seed)
    if seed is None:
        raise TypeError("seed None: expected an integer in [0, 2**64 - 1]")
    if not isinstance(starts, str):
        raise TypeError(f"starts {starts!r}: expected paper, any or tight")
    state_noise = _real(state_noise, "state_noise", 0, 10)
    action_random = _real(action_random, "action_random", 0, 1)
    threads = _integer(threads, "threads", 0, 1024)
    batch = _integer(batch, "batch", 1, 4096)
    if presets is not None and pose is not None:
        raise ValueError("evaluate: give presets or pose, not both")
    given, names, kind = [], [], ""
    if presets is not None:
        file = os.fspath(presets)
        for name, start in _rodcarry.load_presets(file, cpath, sets):
            given.append(tuple(start))
            names.append(name)
        kind = "presets"
    elif pose is not None:
        given = [_pose(pose)]
        text = pose if isinstance(pose, str) else ",".join(repr(float(v)) for v in pose)
        names = ["pose " + text]
        kind = "pose"
    if trials is None:
        trials = len(given) if given else 1000
    trials = _integer(trials, "trials", 1, 10_000_000)
    failures = "" if failures is None else os.fspath(failures)
    if isinstance(target, Model):
        target = target._core
    text = _rodcarry.evaluate(target, trials, seed, starts, state_noise, action_random, given,
                              names, kind, cpath, sets, threads, batch, failures)
    return json.loads(text)


# ---------------------------------------------------------------- runs

def read_run(path):
    """A run directory: {"dir", "run" (run.json), "config" (config.toml),
    "progress" (progress.csv as numpy columns), "models" (final, best and
    the checkpoints that exist)}."""
    d = os.fspath(path)
    if not os.path.isdir(d):
        raise ValueError(f"read_run {d}: not a directory (expected a run directory with run.json, "
                         "config.toml and progress.csv)")
    files = {n: os.path.join(d, n) for n in ("run.json", "config.toml", "progress.csv")}
    if not any(os.path.isfile(f) for f in files.values()):
        raise ValueError(f"read_run {d}: not a run directory (it has no run.json, config.toml "
                         "or progress.csv)")
    out = {"dir": d, "run": None, "config": None, "progress": None}
    if os.path.isfile(files["run.json"]):
        with open(files["run.json"], encoding="utf-8") as f:
            try:
                out["run"] = json.load(f)
            except json.JSONDecodeError as e:
                raise ValueError(f"read_run {files['run.json']}: not JSON ({e})") from None
    if os.path.isfile(files["config.toml"]):
        with open(files["config.toml"], "rb") as f:
            try:
                out["config"] = tomllib.load(f)
            except tomllib.TOMLDecodeError as e:
                raise ValueError(f"read_run {files['config.toml']}: not TOML ({e})") from None
    if os.path.isfile(files["progress.csv"]):
        out["progress"] = _rodcarry.read_progress(files["progress.csv"])
    models = {}
    for name in ("final", "best"):
        if os.path.isfile(os.path.join(d, name, "model.json")):
            models[name] = os.path.join(d, name)
    ck = os.path.join(d, "checkpoints")
    if os.path.isdir(ck):
        steps = sorted((int(n[5:]), n) for n in os.listdir(ck)
                       if n.startswith("step_") and n[5:].isdigit())
        models["checkpoints"] = [os.path.join(ck, n) for _, n in steps]
    out["models"] = models
    return out
