#pragma once
// Model files (SPEC §5): a directory with `weights.pt`, the networks' weights as
// a name → tensor dictionary saved with torch::pickle_save (Python's torch.load
// reads it as a state dict; heterogeneous models prefix "robot1." / "robot2."),
// and `model.json` (algorithm, sizes, interactions, version). Each file is
// written to a temporary name and renamed.
#include <cstdint>
#include <string>
#include <vector>

#include "core/q_network.h"

namespace rodcarry {

struct ModelMeta {
  std::string algorithm;  // homogeneous | heterogeneous | centralized
  int obs_size = 18;
  int actions = 4;
  int hidden = 256;
  int64_t interactions = 0;
  int64_t episodes = 0;
  double shaping = 0;       // Φ scale the model was trained with (to show Q on the paper's scale)
  double reward_scale = 1;  // reward factor it was trained with: paper-scale Q = Q / reward_scale + Φ
  int version = 1;
};

// Number of networks an algorithm has (2 for heterogeneous, else 1).
int network_count(const std::string& algorithm);

void save_model(const std::string& dir, const ModelMeta& meta, std::vector<QNetwork>& nets);

struct LoadedModel {
  ModelMeta meta;
  std::vector<QNetwork> nets;
};

// `path` is a model directory, or a run directory (its final/ model).
// Throws InputError naming the path and what is wrong.
LoadedModel load_model(const std::string& path);

}  // namespace rodcarry
