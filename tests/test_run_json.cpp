// run.json of a run directory: the seed a resume without an intact checkpoint
// starts over from (core/learn/run.h, recorded_run_seed).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "core/learn/run.h"
#include "tests/scratch.h"

using namespace rodcarry;

namespace {
std::string run_with(const std::string& name, const std::string& run_json) {
  const std::string dir = scratch::path(name);
  std::filesystem::create_directories(dir);
  std::ofstream(dir + "/run.json") << run_json;
  return dir;
}
}  // namespace

TEST(RunJson, TheSeedItRecordsIsRead) {
  EXPECT_EQ(recorded_run_seed(run_with("plain", R"({"seed": 7, "algo": "homogeneous"})")), 7u);
  EXPECT_EQ(recorded_run_seed(run_with("top", R"({"seed": 18446744073709551615})")),
            18446744073709551615ull);
}

// Found by fuzzing (tests/fuzz/corpus/run_json/big_seed.json): a seed past
// 2^64 is read as a double, and converting it to an integer was undefined
// (UBSan). A seed that is not a whole number in [0, 2^64) is no seed.
TEST(RunJson, ASeedThatIsNotAnUnsignedIntegerIsNoSeed) {
  for (const char* text :
       {R"({"seed": 18446744073709551616})", R"({"seed": 1e300})", R"({"seed": -1})",
        R"({"seed": -1e300})", R"({"seed": 1.5})", R"({"seed": "7"})", R"({"seed": null})",
        R"({"algo": "homogeneous"})", R"({"seed": 7)", "", "[7]"})
    EXPECT_EQ(recorded_run_seed(run_with("bad", text)), std::nullopt) << text;
  EXPECT_EQ(recorded_run_seed(scratch::path("no_such_run")), std::nullopt);
}
