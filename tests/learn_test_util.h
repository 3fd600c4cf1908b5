#pragma once
// Small helpers the learner tests share: a small fast config, scratch
// directories, whole-file reads, the message of an expected InputError, and
// a network's outputs and weights compared.
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "core/learn/q_network.h"
#include "core/sim/config.h"
#include "core/sim/error.h"
#include "tests/scratch.h"

namespace rodcarry::test_util {

// A small, fast config of `algo`: one training of four envs and small batches.
inline Config small(Algo algo) {
  Config c;
  c.train.algo = algo;
  c.train.num_envs = 4;
  c.train.batch = 32;
  c.train.learning_starts = 200;
  c.train.replay_size = 20000;
  c.train.n_step = 1;
  c.train.shaping = 0;
  c.train.torch_threads = 1;
  c.train.demo_envs = 0;
  c.train.reward_scale = 1;
  c.train.members = 1;   // one training; the Run tests of train.members set it
  c.train.ensemble = 1;  // one network per memory, on one thread; the ensemble tests set it
  c.train.learner_threads = 1;
  c.train.mirror = false;  // each transition once; the mirror tests set it
  return c;
}
inline std::string tmpdir(const std::string& name) { return scratch::path("trainer_" + name); }
inline std::string read_text(const std::string& path) {
  std::ifstream in(path);
  return std::string(std::istreambuf_iterator<char>(in), {});
}
// The message of the InputError that `f` throws, or "no error".
template <class F>
std::string input_error_of(F&& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}

// Q of every output of `net` for one observation.
inline std::vector<float> q_of(QNetwork& net, std::vector<float> x) {
  torch::NoGradGuard g;
  auto q = net->forward(torch::from_blob(x.data(), {1, kObsSize})).contiguous();
  return std::vector<float>(q.data_ptr<float>(), q.data_ptr<float>() + q.numel());
}
// The two networks' parameters are equal, tensor by tensor.
inline bool same_weights(QNetwork& a, QNetwork& b) {
  auto pa = a->parameters(), pb = b->parameters();
  if (pa.size() != pb.size()) return false;
  for (size_t i = 0; i < pa.size(); ++i)
    if (!torch::equal(pa[i], pb[i])) return false;
  return true;
}

}  // namespace rodcarry::test_util
