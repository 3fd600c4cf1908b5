#!/usr/bin/env python3
"""Evaluates the shipped homogeneous model (the protocol of `rodcarry eval`)
and renders one of its episodes to a PNG through the OSMesa renderer.

    PYTHONPATH=build/python python3 python/examples/eval_and_render.py [--out episode.png]
"""
import argparse
import json

import rodcarry

parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("--model", default=rodcarry.shipped_model("homogeneous"))
parser.add_argument("--trials", type=int, default=200)
parser.add_argument("--case", type=int, default=1, help="the shipped case (1-9) to render")
parser.add_argument("--out", default="episode.png")
args = parser.parse_args()

model = rodcarry.load_model(args.model)
print(model)
result = rodcarry.evaluate(model, trials=args.trials, seed=7, starts="any")
print(json.dumps(result, indent=1))

env = rodcarry.parallel_env(render_mode="rgb_array", render_size=(640, 840))
observations, infos = env.reset(options={"preset": args.case})
name = rodcarry.presets()[args.case - 1][0]
while env.agents:
    observations, rewards, terminations, truncations, infos = env.step(model.act(observations))
end = infos["robot_1"]
rodcarry.save_png(args.out, env.render())
print(f"case {args.case} ({name}): {end['outcome']} in {end['step']} steps; wrote {args.out}")
