#pragma once
// The fixed companions of the model and trainer targets, made the way the
// program makes them (save_model, Trainer::save_checkpoint), with fixed seeds:
// - a tiny model (homogeneous, hidden 8, two members): its weights.pt beside
//   the fuzzed model.json, its model.json beside the fuzzed weights.pt;
// - a checkpoint of a short training (2 envs, 600 interactions, updates,
//   weight averaging and the replay memory): the fuzzed trainer state file
//   replaces one of its files.
// fuzz_seeds writes them out to seed the corpora.
#include <torch/torch.h>

#include <filesystem>
#include <string>
#include <vector>

#include "core/learn/model_file.h"
#include "core/learn/trainer.h"

namespace rodcarry::fuzz {

inline ModelMeta tiny_meta() {
  ModelMeta meta;
  meta.algorithm = Algo::Homogeneous;
  meta.hidden = 8;
  meta.members = 2;
  meta.interactions = 1000;
  meta.episodes = 3;
  meta.shaping = 10;
  meta.reward_scale = 0.01;
  return meta;
}

// Writes the tiny model's model.json and weights.pt into `dir`.
inline void write_tiny_model(const std::string& dir) {
  torch::manual_seed(1);
  const ModelMeta meta = tiny_meta();
  std::vector<QNetwork> nets;
  for (int i = 0; i < meta.members * network_count(meta.algorithm); ++i)
    nets.push_back(network_for(meta));
  save_model(dir, meta, nets);
}

// The config of the short training whose checkpoint the trainer target loads.
inline Config tiny_training_config() {
  Config c;
  c.train.num_envs = 2;
  c.train.demo_envs = 1;
  c.train.demo_steps = 200;
  c.train.steps = 2000;
  c.train.batch = 16;
  c.train.replay_size = 1000;
  c.train.learning_starts = 200;
  c.train.update_every = 8;
  c.train.average_over = 200;
  c.train.eps_decay_episodes = 10;
  c.train.select_every = 0;
  c.train.checkpoint_every = 1000;
  c.train.ensemble_lag = 0;
  c.train.members = 1;
  return c;
}

// Trains it for 600 interactions and saves a checkpoint into `dir`.
inline void write_tiny_checkpoint(const std::string& dir) {
  torch::manual_seed(1);
  Trainer t(tiny_training_config(), 5);
  while (t.interactions() < 600) t.step();
  std::filesystem::create_directories(dir);
  t.save_checkpoint(dir);
}

}  // namespace rodcarry::fuzz
