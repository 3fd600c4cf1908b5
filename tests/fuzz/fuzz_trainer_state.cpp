// A checkpoint's trainer state (resume): trainer.json, trainer.pt and the
// replay memory memory0.bin. The first input byte chooses the file (0:
// trainer.json, 1: trainer.pt, 2: memory0.bin, modulo 3), the rest replaces
// it in a copy of a real checkpoint of a short training, which a fresh Trainer
// of that training's config loads with load_checkpoint, as a resume does;
// a checkpoint it accepts must then train (a few steps, with an update).
#include <filesystem>
#include <utility>
#include <vector>

#include "tests/fuzz/fuzz_fixtures.h"
#include "tests/fuzz/fuzz_util.h"

using namespace rodcarry;
namespace fs = std::filesystem;

namespace {
std::string work;
const char* const kFiles[] = {"trainer.json", "trainer.pt", "memory0.bin"};
// The real checkpoint's files (name, bytes), read once. Each input writes
// them out again with an ofstream, which retries a write a signal
// interrupts; std::filesystem::copy_file (sendfile) does not, and
// libFuzzer's timeout alarm (SIGALRM, every few seconds) made it throw EINTR.
std::vector<std::pair<std::string, std::string>> original_files;
}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  const std::string original = fuzz::scratch() + "/checkpoint";
  work = fuzz::scratch() + "/work";
  fuzz::write_tiny_checkpoint(original);
  fs::create_directories(work);
  for (const auto& e : fs::directory_iterator(original)) {
    original_files.emplace_back(e.path().filename().string(),
                                read_file(e.path().string(), int64_t(1) << 30, "the fixture"));
  }
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  for (const auto& [name, bytes] : original_files) fuzz::write_bytes(work + "/" + name, bytes);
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
