// A checkpoint's trainer state (resume): trainer.json, trainer.pt and the
// replay memory memory0.bin. The first input byte chooses the file (0:
// trainer.json, 1: trainer.pt, 2: memory0.bin, modulo 3), the rest replaces
// it in a copy of a real checkpoint of a short training, which a fresh Trainer
// of that training's config loads with load_checkpoint, as a resume does;
// a checkpoint it accepts must then train (a few steps, with an update).
#include <filesystem>

#include "tests/fuzz/fuzz_fixtures.h"
#include "tests/fuzz/fuzz_util.h"

using namespace rodcarry;
namespace fs = std::filesystem;

namespace {
std::string original, work;
const char* const kFiles[] = {"trainer.json", "trainer.pt", "memory0.bin"};
}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  original = fuzz::scratch() + "/checkpoint";
  work = fuzz::scratch() + "/work";
  fuzz::write_tiny_checkpoint(original);
  fs::create_directories(work);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  for (const auto& e : fs::directory_iterator(original))
    fs::copy_file(e.path(), fs::path(work) / e.path().filename(),
                  fs::copy_options::overwrite_existing);
  fuzz::write_bytes(work + "/" + kFiles[data[0] % 3],
                    {reinterpret_cast<const char*>(data + 1), size - 1});
  fuzz::expect_clean([&] {
    Trainer t(fuzz::tiny_training_config(), 5);
    t.load_checkpoint(work);
    // What it accepted must train: four vector steps, at least one update.
    for (int k = 0; k < 4; ++k) t.step();
  });
  return 0;
}
