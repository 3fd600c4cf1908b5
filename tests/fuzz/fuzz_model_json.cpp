// A model directory's model.json (eval, render, gui, ensemble, resume): the
// input is the model.json beside the tiny model's weights.pt, loaded with
// load_model as every command does.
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
  fuzz::write_bytes(model_dir + "/model.json", {reinterpret_cast<const char*>(data), size});
  fuzz::expect_clean([&] {
    model_fingerprint(model_dir);
    LoadedModel m = load_model(model_dir);
    copy_model(m);
  });
  return 0;
}
