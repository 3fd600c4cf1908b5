// A model directory's weights.pt (a zip of a pickled tensor dictionary and
// its tensor records): the input is the weights.pt beside the tiny model's
// model.json, loaded with load_model as every command does.
#include <filesystem>

#include "tests/fuzz/fuzz_fixtures.h"
#include "tests/fuzz/fuzz_util.h"

using namespace rodcarry;

namespace {
std::string model_dir;
}

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  torch::set_num_threads(1);
  model_dir = fuzz::scratch() + "/model";
  fuzz::write_tiny_model(model_dir);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  fuzz::write_bytes(model_dir + "/weights.pt", {reinterpret_cast<const char*>(data), size});
  fuzz::expect_clean([&] { load_model(model_dir); });
  return 0;
}
