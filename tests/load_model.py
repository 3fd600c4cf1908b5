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


class Net(torch.nn.Module):
    """The network of docs/design.md §4, with the head model.json names."""

    def __init__(self, inputs, hidden, actions, head):
        super().__init__()
        self.head = head
        self.fc1 = torch.nn.Linear(inputs, hidden)
        self.fc2 = torch.nn.Linear(hidden, hidden)
        if head == "dueling":
            self.value = torch.nn.Linear(hidden, 1)
            self.advantage = torch.nn.Linear(hidden, actions)
        else:
            self.out = torch.nn.Linear(hidden, actions)

    def forward(self, x):
        x = torch.relu(self.fc2(torch.relu(self.fc1(x))))
        if self.head != "dueling":
            return self.out(x)
        a = self.advantage(x)
        return self.value(x) + a - a.mean(1, keepdim=True)


net = Net(meta["obs_size"], meta["hidden"], meta["actions"], meta.get("head", "plain"))
net.load_state_dict(state)  # strict: every name and shape must match
lines = open(f"{model_dir}/ref.txt").read().split("\n")
x = torch.tensor([float(v) for v in lines[0].split()])
want = torch.tensor([float(v) for v in lines[1].split()])
got = net(x.unsqueeze(0))[0].detach()
err = (got - want).abs().max().item()
print(f"python torch {torch.__version__}: max |dQ| = {err:.3g}")
sys.exit(0 if err < 1e-5 else 1)
