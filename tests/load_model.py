"""Loads a rodcarry model with Python's torch and checks its Q-values.

Usage: load_model.py MODEL_DIR   (MODEL_DIR/ref.txt: the input, then the C++ Q-values)
"""
import json
import sys

import torch

model_dir = sys.argv[1]
meta = json.load(open(f"{model_dir}/model.json"))
state = torch.load(f"{model_dir}/weights.pt")
assert isinstance(state, dict), type(state)
net = torch.nn.Sequential()
net.add_module("fc1", torch.nn.Linear(meta["obs_size"], meta["hidden"]))
net.add_module("relu1", torch.nn.ReLU())
net.add_module("fc2", torch.nn.Linear(meta["hidden"], meta["hidden"]))
net.add_module("relu2", torch.nn.ReLU())
net.add_module("out", torch.nn.Linear(meta["hidden"], meta["actions"]))
net.load_state_dict(state)  # strict: every name and shape must match
lines = open(f"{model_dir}/ref.txt").read().split("\n")
x = torch.tensor([float(v) for v in lines[0].split()])
want = torch.tensor([float(v) for v in lines[1].split()])
got = net(x.unsqueeze(0))[0].detach()
err = (got - want).abs().max().item()
print(f"python torch {torch.__version__}: max |dQ| = {err:.3g}")
sys.exit(0 if err < 1e-5 else 1)
