// Writes the fixtures of fuzz_fixtures.h into a directory (fuzz_seeds DIR):
// DIR/model/{model.json,weights.pt} and DIR/checkpoint/, to seed the corpora.
#include <cstdio>

#include "tests/fuzz/fuzz_fixtures.h"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: fuzz_seeds DIR\n");
    return 2;
  }
  torch::set_num_threads(1);
  rodcarry::fuzz::write_tiny_model(std::string(argv[1]) + "/model");
  rodcarry::fuzz::write_tiny_checkpoint(std::string(argv[1]) + "/checkpoint");
  return 0;
}
