// A checkpoint (core/learn/checkpoint.cpp): its trainer.json as
// Trainer::load_checkpoint reads it; every integer must be a JSON integer in
// its range.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/learn/trainer.h"
#include "core/sim/error.h"
#include "tests/scratch.h"

using namespace rodcarry;

namespace {
Config tiny() {
  Config c;
  c.train.num_envs = 2;
  c.train.demo_envs = 1;
  c.train.demo_steps = 200;
  c.train.steps = 2000;
  c.train.batch = 16;
  c.train.replay_size = 1000;
  c.train.learning_starts = 200;
  c.train.update_every = 8;
  c.train.select_every = 0;
  c.train.members = 1;
  return c;
}

nlohmann::json read_json(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return nlohmann::json::parse(ss.str());
}
}  // namespace

// Found by fuzzing (fuzz_trainer_state): a float where trainer.json holds an
// integer (an RNG word of 3.4e19) was converted by nlohmann, which is
// undefined past the integer's range (UBSan), and a fraction was truncated
// and accepted. Each is refused as a damaged checkpoint; the file as written
// still loads.
TEST(TrainerState, AnIntegerWrittenAsAFloatIsRefused) {
  const std::string dir = scratch::path("checkpoint");
  {
    Trainer t(tiny(), 5);
    while (t.interactions() < 300) t.step();
    std::filesystem::create_directories(dir);
    t.save_checkpoint(dir);
  }
  const nlohmann::json good = read_json(dir + "/trainer.json");
  ASSERT_TRUE(good.contains("state"));
  auto with = [&](const std::function<void(nlohmann::json&)>& edit) {
    nlohmann::json j = good;
    edit(j);
    std::ofstream(dir + "/trainer.json") << j.dump();
    Trainer t(tiny(), 5);
    return t.load_checkpoint(dir);
  };
  EXPECT_TRUE(with([](nlohmann::json&) {}));
  const std::vector<std::pair<const char*, std::function<void(nlohmann::json&)>>> damaged = {
      {"rng word 3.4e19", [](nlohmann::json& j) { j["rng"][1] = 3.4e19; }},
      {"seed 5.5", [](nlohmann::json& j) { j["seed"] = 5.5; }},
      {"seed -1", [](nlohmann::json& j) { j["seed"] = -1; }},
      {"interactions 1e30", [](nlohmann::json& j) { j["interactions"] = 1e30; }},
      {"updates 2.0", [](nlohmann::json& j) { j["updates"] = 2.0; }},
      {"since_update 1e300", [](nlohmann::json& j) { j["state"]["since_update"] = 1e300; }},
      {"env rng -1e30", [](nlohmann::json& j) { j["state"]["env_rngs"][0][0] = -1e30; }},
      {"ep_len 1e10", [](nlohmann::json& j) { j["state"]["ep_len"][0] = 1e10; }},
      {"demo 4294967296", [](nlohmann::json& j) { j["state"]["demo"][0][0] = 4294967296ll; }},
      {"tape action 0.5", [](nlohmann::json& j) { j["state"]["tapes"][0]["actions"][0] = 0.5; }},
  };
  for (const auto& [what, edit] : damaged) EXPECT_THROW(with(edit), InputError) << what;
}
