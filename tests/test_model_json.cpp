// A model directory's model.json as load_model reads it.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "core/learn/model_file.h"
#include "core/sim/error.h"
#include "tests/scratch.h"

using namespace rodcarry;

// Found by fuzzing (the class fuzz_run_json and fuzz_trainer_state found:
// nlohmann converts a float to an integer, undefined past its range): an
// integer field of model.json written as a float (obs_size 18.0, actions
// 1e30) is refused naming the field; the file as written still loads.
TEST(ModelJson, AnIntegerFieldWrittenAsAFloatIsRefused) {
  const std::string dir = scratch::path("model");
  ModelMeta meta;
  meta.hidden = 8;
  meta.interactions = 1000;
  std::vector<QNetwork> nets = {network_for(meta)};
  save_model(dir, meta, nets);
  std::ifstream in(dir + "/model.json");
  const nlohmann::json good = nlohmann::json::parse(in);
  EXPECT_EQ(load_model(dir).meta.hidden, 8);
  for (const auto& [key, value] :
       std::vector<std::pair<std::string, double>>{{"obs_size", 18.0},
                                                   {"actions", 1e30},
                                                   {"interactions", 1e30},
                                                   {"episodes", -1e300},
                                                   {"version", 1.0}}) {
    nlohmann::json j = good;
    j[key] = value;
    std::ofstream(dir + "/model.json") << j.dump();
    try {
      load_model(dir);
      ADD_FAILURE() << key << " " << value << " was accepted";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("\"" + key + "\""), std::string::npos) << e.what();
    }
  }
}
