#!/usr/bin/env python3
"""Env steps per second from Python: VectorEnv(64) and one parallel_env, with
random actions (drawn before the clock starts, so numpy's generator is not
what is measured). Compare with `build/app/rodcarry bench env` (C++ alone).

    PYTHONPATH=build/python python3 python/examples/bench.py [--seconds 5]
"""
import argparse
import os
import time

import numpy as np

import rodcarry

parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("--seconds", type=float, default=5.0, help="time per measurement")
parser.add_argument("--num-envs", type=int, default=64)
args = parser.parse_args()


def rates(steps, t0, c0):
    """Steps per second of wall time, and per second of this process's CPU
    time (what a core of its own would give on a busy machine)."""
    return steps / (time.perf_counter() - t0), steps / (time.process_time() - c0)


def bench_vector(n, seconds):
    vec = rodcarry.VectorEnv(n, starts="any")
    vec.reset(seed=1)
    actions = np.random.default_rng(0).integers(0, 4, (256, n, 2))
    steps, t0, c0 = 0, time.perf_counter(), time.process_time()
    while time.perf_counter() - t0 < seconds:
        for a in actions:
            vec.step(a)
        steps += len(actions) * n
    return rates(steps, t0, c0)


def bench_parallel(seconds):
    env = rodcarry.parallel_env(starts="any")
    env.reset(seed=1)
    rng = np.random.default_rng(0)
    actions = [{"robot_1": int(a), "robot_2": int(b)} for a, b in rng.integers(0, 4, (4096, 2))]
    steps, t0, c0 = 0, time.perf_counter(), time.process_time()
    while time.perf_counter() - t0 < seconds:
        for a in actions:
            env.step(a)
            if not env.agents:
                env.reset()
        steps += len(actions)
    return rates(steps, t0, c0)


print(f"load average before: {os.getloadavg()[0]:.2f}")
v = bench_vector(args.num_envs, args.seconds)
p = bench_parallel(args.seconds)
print(f"VectorEnv({args.num_envs}), random actions: {v[0]:,.0f} env steps/s "
      f"({v[1]:,.0f} per CPU second)")
print(f"parallel_env, random actions (dicts, episodes reset): {p[0]:,.0f} env steps/s "
      f"({p[1]:,.0f} per CPU second)")
print(f"load average after: {os.getloadavg()[0]:.2f}")
