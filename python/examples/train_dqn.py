#!/usr/bin/env python3
"""A short DQN in plain PyTorch on rodcarry.VectorEnv: one Q-network shared by
both robots (the homogeneous learner's idea), double-DQN targets, uniform
replay, and the team potential -k (d1 + d2) as potential-based shaping
(rodcarry.potential). A few minutes on one core; it prints the greedy
policy's evaluation (rodcarry.evaluate, the protocol of `rodcarry eval`)
before and after, and how far from the exit line its episodes end.

    PYTHONPATH=build/python python3 python/examples/train_dqn.py [--steps 400000]

Measured (400,000 env steps, about 4 minutes on a loaded 2-core machine):
the greedy policy's episodes from 200 'any' starts (seed 7) end on a wall 53
times instead of 165 (the untrained network's), and 40 episodes end 5.1 m
from the exit line on average instead of 7.3 m; none gets out yet (the
shipped models train for 3 M interactions per member).

This is a demonstration of the API, not the project's learner: `rodcarry
train` trains the shipped models (3 M interactions per member, with
n-step returns, weight averaging, demonstrations and ensembles).
"""
import argparse
import time

import numpy as np
import torch
from torch import nn

import rodcarry

parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("--steps", type=int, default=400_000, help="env steps to train for")
parser.add_argument("--num-envs", type=int, default=32)
parser.add_argument("--seed", type=int, default=1)
parser.add_argument("--eval-trials", type=int, default=200)
parser.add_argument("--door-starts", type=float, default=0.0,
                    help="share of training starts within 3 m of the south wall")
parser.add_argument("--save", default="", help="write the trained network's state dict here")
args = parser.parse_args()

torch.set_num_threads(1)
torch.manual_seed(args.seed)
rng = np.random.default_rng(args.seed)

GAMMA = 0.99
SHAPING = 10.0        # Φ = -SHAPING (d1 + d2), as train.shaping
REWARD_SCALE = 0.01   # the network sees reward · scale, as train.reward_scale
BATCH, LR, TAU = 256, 5e-4, 0.01
UPDATE_EVERY = 1      # gradient updates per vector step
CAPACITY = 400_000
EPS_END, EPS_FRACTION = 0.05, 0.5
LEARNING_STARTS = 10_000


def network():
    return nn.Sequential(nn.Linear(18, 128), nn.ReLU(), nn.Linear(128, 128), nn.ReLU(),
                         nn.Linear(128, 4))


online, target = network(), network()
target.load_state_dict(online.state_dict())
opt = torch.optim.Adam(online.parameters(), lr=LR)


class Replay:
    def __init__(self, capacity):
        self.s = np.zeros((capacity, 18), np.float32)
        self.s2 = np.zeros((capacity, 18), np.float32)
        self.a = np.zeros(capacity, np.int64)
        self.r = np.zeros(capacity, np.float32)
        self.d = np.zeros(capacity, np.float32)
        self.n, self.i, self.cap = 0, 0, capacity

    def add(self, s, a, r, s2, d):
        k = len(a)
        idx = (self.i + np.arange(k)) % self.cap
        self.s[idx], self.a[idx], self.r[idx], self.s2[idx], self.d[idx] = s, a, r, s2, d
        self.i = (self.i + k) % self.cap
        self.n = min(self.n + k, self.cap)

    def sample(self, k):
        idx = rng.integers(0, self.n, k)
        return (torch.from_numpy(self.s[idx]), torch.from_numpy(self.a[idx]),
                torch.from_numpy(self.r[idx]), torch.from_numpy(self.s2[idx]),
                torch.from_numpy(self.d[idx]))


def greedy(obs):
    """The policy for rodcarry.evaluate: (n, 2, 18) -> (n, 2) actions."""
    with torch.no_grad():
        q = online(torch.from_numpy(obs.reshape(-1, 18)))
    return q.argmax(1).reshape(-1, 2).numpy()


def measure(label):
    r = rodcarry.evaluate(greedy, trials=args.eval_trials, seed=7, starts="any")
    # Where its episodes end: the mean distance to go of the two robots (m).
    env = rodcarry.parallel_env(starts="any")
    ends = []
    for k in range(40):
        obs, infos = env.reset(seed=1000 + k)
        while env.agents:
            joint = np.stack([obs[a] for a in rodcarry.AGENTS])
            a1, a2 = greedy(joint[None])[0]
            obs, _, _, _, infos = env.step({"robot_1": a1, "robot_2": a2})
        ends.append(0.5 * (infos["robot_1"]["distance_to_go"] +
                           infos["robot_2"]["distance_to_go"]))
    o = r["outcomes"]
    print(f"{label}: success rate {r['success_rate']:.3f} on {r['trials']} 'any' starts "
          f"(success {o['success']}, wall {o['wall']}, timeout {o['timeout']}); "
          f"mean distance to go at the end {np.mean(ends):.2f} m (40 episodes)", flush=True)
    return r


before = measure("before training")
vec = rodcarry.VectorEnv(args.num_envs, starts="any", seed=args.seed,
                         door_starts=args.door_starts)
obs, _ = vec.reset(seed=args.seed)
phi = rodcarry.potential(obs, SHAPING)
replay = Replay(CAPACITY)
episodes, successes, returns, ret = 0, [], [], np.zeros(args.num_envs)
t0, steps, last_print = time.perf_counter(), 0, 0
while steps < args.steps:
    eps = max(EPS_END, 1.0 - (1.0 - EPS_END) * steps / (EPS_FRACTION * args.steps))
    actions = greedy(obs)
    explore = rng.random(actions.shape) < eps
    actions[explore] = rng.integers(0, 4, explore.sum())
    nobs, rew, term, trunc, infos = vec.step(actions)
    final = infos["final_observation"]
    phi2 = rodcarry.potential(final, SHAPING) * (~term)  # Φ = 0 at terminal states
    shaped = (rew[:, 0] + GAMMA * phi2 - phi) * REWARD_SCALE
    # Both robots' transitions: robot r's view, robot r's action, the team reward.
    replay.add(obs.reshape(-1, 18), actions.reshape(-1), np.repeat(shaped, 2),
               final.reshape(-1, 18), np.repeat(term.astype(np.float32), 2))
    ret += rew[:, 0]
    for e in np.flatnonzero(term | trunc):
        episodes += 1
        successes.append(infos["outcome"][e] == 1)
        returns.append(ret[e])
        ret[e] = 0
    obs = nobs
    phi = rodcarry.potential(obs, SHAPING)
    steps += args.num_envs
    if replay.n >= LEARNING_STARTS:
        for _ in range(UPDATE_EVERY):
            s, a, r, s2, d = replay.sample(BATCH)
            with torch.no_grad():
                best = online(s2).argmax(1, keepdim=True)
                y = r + GAMMA * (1 - d) * target(s2).gather(1, best).squeeze(1)
            q = online(s).gather(1, a[:, None]).squeeze(1)
            loss = nn.functional.smooth_l1_loss(q, y)
            opt.zero_grad()
            loss.backward()
            opt.step()
            with torch.no_grad():
                for p, tp in zip(online.parameters(), target.parameters()):
                    tp.mul_(1 - TAU).add_(TAU * p)
    if steps - last_print >= 50_000:
        last_print = steps
        recent = successes[-200:]
        print(f"{steps:>8} steps  {time.perf_counter() - t0:6.1f} s  eps {eps:.2f}  "
              f"episodes {episodes}  success(last 200) {np.mean(recent) if recent else 0:.2f}  "
              f"return(last 200) {np.mean(returns[-200:]) if returns else 0:.1f}", flush=True)
print(f"trained {steps} env steps ({episodes} episodes) in {time.perf_counter() - t0:.0f} s")
after = measure("after training")
if args.save:
    torch.save(online.state_dict(), args.save)
