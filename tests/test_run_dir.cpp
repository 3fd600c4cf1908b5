// The run directory (core/sim/run_dir.h) and a run in it (core/learn/run.h):
// what --out and --force may take, what a resume refuses, what a model path
// names. Real runs in scratch directories, fixed seeds.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "core/learn/model_file.h"
#include "core/learn/run.h"
#include "core/sim/error.h"
#include "core/sim/files.h"
#include "core/sim/run_dir.h"
#include "tests/learn_test_util.h"
#include "tests/scratch.h"

using namespace rodcarry;
using test_util::input_error_of;
using test_util::read_text;
namespace fs = std::filesystem;

namespace {

Config tiny() {
  Config c;
  c.train.algo = Algo::Homogeneous;
  c.train.num_envs = 4;
  c.train.batch = 32;
  c.train.learning_starts = 200;
  c.train.replay_size = 20000;
  c.train.torch_threads = 1;
  c.train.demo_envs = 0;
  c.train.members = 1;
  c.train.steps = 2400;
  c.train.checkpoint_every = 1200;
  c.train.select_every = 0;
  c.train.ensemble_lag = 0;
  c.task.horizon = 60;
  return c;
}

std::string dir_of(const std::string& name) { return scratch::path("run_" + name); }

void train_to_end(const std::string& dir, uint64_t seed = 3) {
  RunSetup s;
  s.dir = dir;
  auto run = Run::create(tiny(), seed, s);
  ASSERT_TRUE(run->train());
}

void write_text(const std::string& path, const std::string& text) {
  std::ofstream(path, std::ios::trunc) << text;
}

// progress.csv cut to its header and first `rows` rows.
void keep_rows(const std::string& dir, size_t rows) {
  std::istringstream in(read_text(run_progress_path(dir)));
  std::string line, out;
  for (size_t k = 0; k <= rows && std::getline(in, line); ++k) out += line + "\n";
  write_text(run_progress_path(dir), out);
}

void edit_trainer_json(const std::string& cp, const char* key, int64_t value) {
  const std::string path = (fs::path(cp) / "trainer.json").string();
  auto j = nlohmann::json::parse(read_text(path));
  j[key] = value;
  write_text(path, j.dump(1) + "\n");
}

std::unique_ptr<Run> resume(const std::string& dir) {
  RunSetup s;
  s.dir = dir;
  return Run::resume(s, nullptr);
}

}  // namespace

TEST(RunDir, EveryRunWritesRunJsonWithItsFormatFirst) {
  const std::string dir = dir_of("format");
  RunSetup s;
  s.dir = dir;
  auto run = Run::create(tiny(), 5, s);
  const auto record = read_run_record(dir);
  ASSERT_TRUE(record.has_value());
  EXPECT_EQ(record->format, kRunFormat);
  EXPECT_EQ(record->seed, 5u);
  EXPECT_EQ(record->algo, "homogeneous");
  EXPECT_TRUE(is_run_dir(dir));
}

TEST(RunDir, OutRefusesAFolderThatIsNotARunAndTheRoot) {
  const std::string dir = dir_of("foreign");
  fs::create_directories(dir);
  write_text(dir + "/thesis.tex", "mine");
  RunSetup s;
  s.dir = dir;
  s.force = true;
  EXPECT_NE(input_error_of([&] { Run::create(tiny(), 1, s); }).find("holds no run"),
            std::string::npos);
  EXPECT_EQ(read_text(dir + "/thesis.tex"), "mine");
  EXPECT_FALSE(fs::exists(dir + "/run.json"));
  EXPECT_FALSE(fs::exists(dir + "/lock"));
  // The root through make_out_dir alone: a build that took it would write nothing there.
  EXPECT_NE(input_error_of([&] { make_out_dir("--out", "/"); }).find("root"), std::string::npos);
  EXPECT_NE(input_error_of([&] { make_out_dir("--out", "/tmp/.."); }).find("root"),
            std::string::npos);
}

TEST(RunDir, ForceMovesARunWithModelsAsideNeverDeletingThem) {
  // A shipped-model-like run: models in final/, best/ and checkpoints, no trainer state.
  const std::string dir = dir_of("force");
  train_to_end(dir);
  for (const CheckpointDir& c : list_checkpoints(dir)) {
    fs::remove(fs::path(c.path) / "trainer.json");
    fs::remove(fs::path(c.path) / "trainer.pt");
  }
  const std::string weights = read_text(run_final_dir(dir) + "/weights.pt");
  const std::string why = input_error_of([&] { resume(dir); });
  EXPECT_NE(why.find("no trainer state"), std::string::npos) << why;
  EXPECT_NE(why.find(".replaced-"), std::string::npos) << why;
  std::string said;
  RunSetup s;
  s.dir = dir;
  s.force = true;
  s.say = [&](const std::string& t) { said += t; };
  auto run = Run::create(tiny(), 3, s);
  const auto at = said.find("moved to ");
  ASSERT_NE(at, std::string::npos) << said;
  const std::string aside = said.substr(at + 9, said.find(' ', at + 9) - at - 9);
  EXPECT_EQ(read_text(run_final_dir(aside) + "/weights.pt"), weights);
  EXPECT_EQ(model_checkpoints(aside).size(), 2u);
  EXPECT_FALSE(fs::exists(run_final_dir(dir)));
}

TEST(RunDir, ARunStoppedBeforeItsProgressCsvResumesFromNothing) {
  const std::string dir = dir_of("early");
  {
    RunSetup s;
    s.dir = dir;
    auto run = Run::create(tiny(), 4, s);
  }
  fs::remove(run_progress_path(dir));
  auto run = resume(dir);
  EXPECT_TRUE(run->resumed_from().empty());
  EXPECT_EQ(run->seed(), 4u);
  EXPECT_TRUE(run->train());
  EXPECT_TRUE(fs::exists(run_final_dir(dir) + "/model.json"));
}

TEST(RunDir, ResumeRefusesAProgressCsvShorterThanTheCheckpoint) {
  const std::string dir = dir_of("short");
  train_to_end(dir);
  keep_rows(dir, 3);
  const std::string why = input_error_of([&] { resume(dir); });
  EXPECT_NE(why.find("progress.csv holds 3 episodes"), std::string::npos) << why;
  EXPECT_NE(why.find("trainer.json"), std::string::npos) << why;
}

TEST(RunDir, ResumeRefusesEpisodesEditedBackwards) {
  const std::string dir = dir_of("episodes");
  train_to_end(dir);
  for (const CheckpointDir& c : list_checkpoints(dir)) edit_trainer_json(c.path, "episodes", 2);
  const std::string why = input_error_of([&] { resume(dir); });
  EXPECT_NE(why.find("records 2 episodes"), std::string::npos) << why;
}

TEST(RunDir, ResumeRefusesInteractionsEditedBackwards) {
  const std::string dir = dir_of("interactions");
  train_to_end(dir);
  for (const CheckpointDir& c : list_checkpoints(dir))
    edit_trainer_json(c.path, "interactions", 1000);
  const std::string why = input_error_of([&] { resume(dir); });
  EXPECT_NE(why.find("after the 1000 interactions"), std::string::npos) << why;
}

TEST(RunDir, ResumeRefusesARunJsonOfAnotherSeedOrAlgorithm) {
  const std::string dir = dir_of("record");
  train_to_end(dir, 3);
  RunRecord r = *read_run_record(dir);
  r.seed = 99;
  write_run_record(dir, r);
  std::string why = input_error_of([&] { resume(dir); });
  EXPECT_NE(why.find("seed 99"), std::string::npos) << why;
  EXPECT_NE(why.find("seed 3"), std::string::npos) << why;
  r.seed = 3;
  r.algo = "centralized";
  write_run_record(dir, r);
  why = input_error_of([&] { resume(dir); });
  EXPECT_NE(why.find("'centralized'"), std::string::npos) << why;
  EXPECT_NE(why.find("'homogeneous'"), std::string::npos) << why;
}

TEST(RunDir, ARefusedResumeLeavesNoLockFile) {
  const std::string dir = dir_of("nolock");
  train_to_end(dir);
  fs::remove(dir + "/lock");
  keep_rows(dir, 1);
  EXPECT_NE(input_error_of([&] { resume(dir); }), "no error");
  EXPECT_FALSE(fs::exists(dir + "/lock"));
}

TEST(RunDir, AModelPathOfARunWithoutFinalNamesItsNewestCheckpoint) {
  const std::string dir = dir_of("training");
  train_to_end(dir);
  fs::remove_all(run_final_dir(dir));
  const std::string why = input_error_of([&] { load_model(dir); });
  EXPECT_NE(why.find("final/ does not exist yet"), std::string::npos) << why;
  EXPECT_NE(why.find(run_checkpoint_dir(dir, 2400)), std::string::npos) << why;
  EXPECT_EQ(resolve_model_path(run_checkpoint_dir(dir, 1200)), run_checkpoint_dir(dir, 1200));
}

TEST(RunDir, AResumedRunGoesOnAsOneThatWasNeverStopped) {
  // One loop (Run::train) whether the run is stopped and resumed or not.
  const std::string whole = dir_of("whole"), parts = dir_of("parts");
  train_to_end(whole);
  {
    std::atomic<bool> stop{false};
    RunSetup s;
    s.dir = parts;
    s.stop = &stop;
    auto run = Run::create(tiny(), 3, s);
    EXPECT_FALSE(run->train([&](const rodcarry::Run& r) {
      if (r.trainer().interactions() >= 1500) stop = true;
    }));
    EXPECT_TRUE(run->interrupted());
  }
  EXPECT_TRUE(resume(parts)->train());
  EXPECT_EQ(read_text(run_final_dir(whole) + "/weights.pt"),
            read_text(run_final_dir(parts) + "/weights.pt"));
}

namespace {
std::string run_json_dir(const std::string& name, const std::string& run_json) {
  const std::string dir = scratch::path("run_json_" + name);
  fs::create_directories(dir);
  std::ofstream(dir + "/run.json") << run_json;
  return dir;
}
}  // namespace

TEST(RunJson, TheSeedItRecordsIsRead) {
  EXPECT_EQ(read_run_record(run_json_dir("plain", R"({"seed": 7, "algo": "homogeneous"})"))->seed,
            7u);
  EXPECT_EQ(read_run_record(
                run_json_dir("top", R"({"seed": 18446744073709551615, "algo": "homogeneous"})"))
                ->seed,
            18446744073709551615ull);
  EXPECT_EQ(read_run_record(scratch::path("no_such_run")), std::nullopt);
}

// Found by fuzzing (tests/fuzz/corpus/run_json/big_seed.json): a seed past
// 2^64 is read as a double, and converting it to an integer was undefined
// (UBSan). A seed that is not a whole number in [0, 2^64) makes run.json not
// rodcarry's: refused, naming the file.
TEST(RunJson, ASeedThatIsNotAnUnsignedIntegerIsRefused) {
  for (const char* seed :
       {"18446744073709551616", "1e300", "-1", "-1e300", "1.5", "\"7\"", "null"}) {
    const std::string dir =
        run_json_dir("bad", std::string(R"({"algo": "homogeneous", "seed": )") + seed + "}");
    const std::string e = input_error_of([&] { read_run_record(dir); });
    EXPECT_NE(e.find("run.json"), std::string::npos) << seed << ": " << e;
  }
  for (const char* text : {R"({"algo": "homogeneous"})", R"({"seed": 7)", "", "[7]"})
    EXPECT_NE(input_error_of([&] { read_run_record(run_json_dir("bad", text)); }), "no error")
        << text;
}

// Found by fuzzing (tests/fuzz/corpus/run_json/format_past_int.json): a
// "format" (or "members") past an int was converted to one (UBSan); so were
// member seeds written as floats.
TEST(RunJson, FormatMembersAndMemberSeedsMustBeIntegersInRange) {
  for (const char* field :
       {R"("format": 92233720368547758082)", R"("format": 1.5)", R"("format": -1)",
        R"("members": 3e9)", R"("members": "2")", R"("member_seeds": [1, 2.5])",
        R"("member_seeds": [1e30])", R"("member_seeds": [-4])"}) {
    const std::string dir = run_json_dir(
        "bad_int", std::string(R"({"algo": "homogeneous", "seed": 1, )") + field + "}");
    const std::string e = input_error_of([&] { read_run_record(dir); });
    EXPECT_NE(e.find("run.json"), std::string::npos) << field << ": " << e;
  }
  const std::string ok = run_json_dir(
      "good_int",
      R"({"algo": "homogeneous", "seed": 1, "format": 1, "members": 2, "member_seeds": [1, 18446744073709551615]})");
  const auto r = read_run_record(ok);
  ASSERT_TRUE(r.has_value());
  EXPECT_EQ(r->members, 2);
  EXPECT_EQ(r->member_seeds.back(), 18446744073709551615ull);
}

TEST(RunDir, RunJsonKeepsTheTimeToPolicyAndRefusesImpossibleValues) {
  const std::string dir = dir_of("ttp_json");
  fs::create_directories(dir);
  RunRecord r;
  r.seed = 3;
  r.algo = "homogeneous";
  r.time_to_policy = {{0.90, 1500000, 181.5, 0.915}, {0.95, 2500000, 300.25, 0.96}};
  write_run_record(dir, r);
  const auto back = read_run_record(dir);
  ASSERT_TRUE(back.has_value());
  ASSERT_EQ(back->time_to_policy.size(), 2u);
  EXPECT_EQ(back->time_to_policy[1].level, 0.95);
  EXPECT_EQ(back->time_to_policy[1].interactions, 2500000);
  EXPECT_EQ(back->time_to_policy[1].seconds, 300.25);
  EXPECT_EQ(back->time_to_policy[0].validation, 0.915);
  for (const char* bad :
       {R"([{"level": 0.9, "interactions": -5, "seconds": 1, "validation": 0.9}])",
        R"([{"level": 0.9, "interactions": 1e30, "seconds": 1, "validation": 0.9}])",
        R"([{"level": 1.5, "interactions": 5, "seconds": 1, "validation": 0.9}])",
        R"([{"level": 0.9, "interactions": 5, "seconds": -1, "validation": 0.9}])",
        R"([{"level": 0.9, "interactions": 5, "seconds": 1}])"}) {
    write_text(run_json_path(dir),
               std::string(R"({"seed": 3, "algo": "homogeneous", "format": 1,)") +
                   R"( "time_to_policy": )" + bad + "}");
    EXPECT_NE(input_error_of([&] { read_run_record(dir); }).find("run.json"), std::string::npos)
        << bad;
  }
}

TEST(RunDir, AResumeForgetsTheLevelsReachedAfterItsCheckpoint) {
  const std::string dir = dir_of("ttp_resume");
  train_to_end(dir);  // 2400 interactions, checkpoints at 1200 and 2400
  fs::remove_all(run_final_dir(dir));
  fs::remove_all(run_checkpoint_dir(dir, 2400));
  RunRecord r = *read_run_record(dir);
  r.time_to_policy = {{0.90, 1200, 10, 0.91}, {0.95, 2400, 20, 0.955}};
  write_run_record(dir, r);
  auto run = resume(dir);
  ASSERT_EQ(run->trainer().interactions(), 1200);
  ASSERT_EQ(run->time_to_policy().size(), 1u);  // the 0.95 at 2400 is past the checkpoint
  EXPECT_EQ(run->time_to_policy()[0].interactions, 1200);
  const auto on_disk = read_run_record(dir);
  ASSERT_EQ(on_disk->time_to_policy.size(), 1u);
  EXPECT_EQ(on_disk->time_to_policy[0].level, 0.90);
}

TEST(RunDir, EveryLevelRecordedWasReachedByAValidationAtAValidationPoint) {
  const std::string dir = dir_of("ttp_run");
  Config c = tiny();
  c.train.select_every = 600;
  c.train.select_trials = 4;
  RunSetup s;
  s.dir = dir;
  auto run = Run::create(c, 11, s);
  ASSERT_TRUE(run->train());
  const auto record = read_run_record(dir);
  ASSERT_EQ(record->time_to_policy.size(), run->time_to_policy().size());
  ASSERT_GE(run->last_validated(), 0);
  for (const PolicyTime& p : record->time_to_policy) {
    EXPECT_GE(p.validation, p.level);
    EXPECT_EQ(p.interactions % c.train.select_every, 0);
    EXPECT_GT(p.seconds, 0);
  }
  // Not reached: no validation of this run came to the level.
  if (record->time_to_policy.empty()) {
    EXPECT_LT(run->best_rate(), kPolicyLevels[0]);
  }
}
