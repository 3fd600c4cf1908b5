#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/sim/config.h"
#include "core/sim/error.h"
#include "tests/scratch.h"

using namespace rodcarry;

namespace {
std::string write_temp(const std::string& name, const std::string& text) {
  const std::string p = scratch::path("cfg_" + name);
  std::ofstream(p) << text;
  return p;
}
std::string message(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(Config, DefaultsAreTheSpecNumbers) {
  Config c;
  EXPECT_NO_THROW(validate(c));
  EXPECT_EQ(c.task.door_width, 2.0);
  EXPECT_EQ(c.task.rod_length, 2.0);
  EXPECT_EQ(c.task.horizon, 1000);
  EXPECT_DOUBLE_EQ(c.task.control_period, 0.05);
  EXPECT_EQ(c.task.reward, RewardForm::Dense);
}

TEST(Config, ResolvedTomlRoundTrips) {
  Config c;
  apply_override(c, "task.horizon=321");
  apply_override(c, "task.reward=sparse");
  apply_override(c, "task.turn_rate=0.9");
  const std::string path = write_temp("round.toml", to_toml(c));
  Config back = load_config(path);
  EXPECT_EQ(back.task.horizon, 321);
  EXPECT_EQ(back.task.reward, RewardForm::Sparse);
  EXPECT_DOUBLE_EQ(back.task.turn_rate, 0.9);
  EXPECT_EQ(to_toml(back), to_toml(c));
}

TEST(Config, BadKeysAndValuesNameTheKeyAndTheRange) {
  std::string m = message([] { load_config(write_temp("unknown.toml", "[task]\nhorizn = 3\n")); });
  EXPECT_NE(m.find("unknown key 'task.horizn'"), std::string::npos) << m;
  m = message([] { load_config(write_temp("range.toml", "[task]\nhorizon = 0\n")); });
  EXPECT_NE(m.find("task.horizon = 0"), std::string::npos) << m;
  EXPECT_NE(m.find("[1, 1000000]"), std::string::npos) << m;
  m = message([] { load_config(write_temp("type.toml", "[task]\nhorizon = 2.5\n")); });
  EXPECT_NE(m.find("wrong type"), std::string::npos) << m;
  m = message([] { load_config(write_temp("syntax.toml", "[task\n")); });
  EXPECT_NE(m.find("cfg_syntax.toml"), std::string::npos) << m;
  Config c;
  m = message([&] { apply_override(c, "task.reward=lots"); });
  EXPECT_NE(m.find("dense, sparse"), std::string::npos) << m;
  m = message([&] { apply_override(c, "task.substeps=abc"); });
  EXPECT_NE(m.find("'abc' is not an integer"), std::string::npos) << m;
  m = message([&] { apply_override(c, "nokey"); });
  EXPECT_NE(m.find("key=value"), std::string::npos) << m;
  m = message([&] { apply_override(c, "task.door_width=12"); });
  EXPECT_NE(m.find("task.door_width"), std::string::npos) << m;
  EXPECT_EQ(c.task.reward, RewardForm::Dense) << "a refused override must not be half-applied";
}

TEST(Config, EveryKeyIsDocumented) {
  std::ifstream in(std::string(RODCARRY_SOURCE_DIR) + "/docs/config.md");
  ASSERT_TRUE(in) << "docs/config.md is missing";
  std::stringstream ss;
  ss << in.rdbuf();
  for (const auto& key : config_keys())
    EXPECT_NE(ss.str().find("`" + key + "`"), std::string::npos)
        << key << " is not in docs/config.md";
}

TEST(Config, StartSharesAddUpToAtMostOne) {
  Config c;
  c.train.paper_starts = 0.7;
  c.train.tight_starts = 0.3;
  EXPECT_NO_THROW(validate(c));
  c.train.tight_starts = 0.4;
  try {
    validate(c);
    FAIL() << "paper 0.7 + tight 0.4 accepted";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("train.tight_starts = 0.4"), std::string::npos) << m;
    EXPECT_NE(m.find("train.paper_starts = 0.7"), std::string::npos) << m;
    EXPECT_NE(m.find("at most 1"), std::string::npos) << m;
    EXPECT_EQ(m.find('\n'), std::string::npos) << m;
  }
}

TEST(Config, AReplayMemoryOverHalfThePhysicalMemoryIsRefusedCountingItsMarkFlags) {
  // Each slot holds a transition (160 bytes) and its one-byte mark flag: the
  // largest memory that 160 bytes per slot would let through is refused.
  const double limit = 0.5 * physical_memory_bytes();
  Config c;
  c.train.algo = Algo::Heterogeneous;  // two memories
  c.train.members = 1;
  const int64_t n = int64_t(limit / (2.0 * kTransitionBytes));
  if (!(limit > 0) || n > 100000000)
    GTEST_SKIP() << "physical memory unknown or beyond train.replay_size's range";
  c.train.replay_size = n;
  EXPECT_EQ(replay_memory_bytes(c.train), n * 2 * 161);
  const std::string m = message([&] { validate(c); });
  EXPECT_NE(m.find("train.replay_size = " + std::to_string(n) + " needs"), std::string::npos) << m;
  EXPECT_NE(m.find("(2 memories of 161 bytes per transition)"), std::string::npos) << m;
  c.train.replay_size = int64_t(limit / (2.0 * kSlotBytes));
  EXPECT_EQ(message([&] { validate(c); }), "");
  // Every member of a run (train.members) has memories of its own.
  c.train.members = 2;
  EXPECT_EQ(replay_memory_bytes(c.train), c.train.replay_size * 4 * 161);
  const std::string two = message([&] { validate(c); });
  EXPECT_NE(two.find("(4 memories of 161 bytes per transition)"), std::string::npos) << two;
}

TEST(Config, MembersAndUpdateRateDefaultToTheLearnersOwn) {
  // train.members and train.update_every left unset take the learner's own:
  // 1 member (of two networks on two threads) updating every 24
  // interactions for centralized and every 16 for homogeneous, 3 members for
  // heterogeneous, each of its networks every 32.
  const struct {
    Algo algo;
    int members, update_every, period, threads;
  } own[] = {{Algo::Homogeneous, 1, 16, 16, 2},
             {Algo::Heterogeneous, 3, 16, 32, 3},
             {Algo::Centralized, 1, 24, 24, 2}};
  for (const auto& o : own) {
    Config c;
    c.train.algo = o.algo;
    EXPECT_EQ(member_count(c.train), o.members) << name_of(o.algo);
    EXPECT_EQ(update_period(c.train), o.period) << name_of(o.algo);
    EXPECT_EQ(training_threads(c.train), o.threads) << name_of(o.algo);
    // resolved() writes them out, as a run's config.toml records them.
    const Config r = resolved(c);
    EXPECT_EQ(r.train.members, o.members) << name_of(o.algo);
    EXPECT_EQ(r.train.update_every, o.update_every) << name_of(o.algo);
    EXPECT_EQ(update_period(r.train), o.period) << name_of(o.algo);
    // What a config prints (rodcarry config, a run's config.toml) is always
    // resolved: the learner's own values, never the unset sentinel.
    EXPECT_EQ(to_toml(r), to_toml(c));
    EXPECT_NE(to_toml(c).find("members = " + std::to_string(o.members) + "  #"), std::string::npos);
    // A learner's own value is no difference; another value is one.
    EXPECT_TRUE(config_differences(r, c).empty()) << config_differences(r, c).front();
    Config one = c;
    one.train.members = 4;
    ASSERT_EQ(config_differences(one, c).size(), 1u);
    EXPECT_EQ(config_differences(one, c)[0],
              "train.members = 4 (was " + std::to_string(o.members) + ")");
  }
  // A value given wins for every learner; the heterogeneous learner's own
  // key wins over train.update_every until it is 0.
  Config c;
  c.train.update_every = 40;
  c.train.members = 1;
  EXPECT_EQ(member_count(c.train), 1);
  EXPECT_EQ(update_period(c.train), 40);
  c.train.algo = Algo::Centralized;
  EXPECT_EQ(update_period(c.train), 40);
  c.train.algo = Algo::Heterogeneous;
  EXPECT_EQ(update_period(c.train), 32);
  c.train.heterogeneous_update_every = 48;
  EXPECT_EQ(update_period(c.train), 48);
  c.train.heterogeneous_update_every = 0;
  EXPECT_EQ(update_period(c.train), 40);
  // train.heterogeneous_update_every is the heterogeneous learner's alone:
  // for the others a different value is no difference.
  Config het, het48, cen, cen48;
  het.train.algo = het48.train.algo = Algo::Heterogeneous;
  cen.train.algo = cen48.train.algo = Algo::Centralized;
  het48.train.heterogeneous_update_every = cen48.train.heterogeneous_update_every = 48;
  EXPECT_EQ(config_differences(het48, het),
            std::vector<std::string>{"train.heterogeneous_update_every = 48 (was 32)"});
  EXPECT_TRUE(config_differences(cen48, cen).empty());
  // Left out of a file, both keys take the learner's own values; 0 is no
  // longer a value a user writes (it was the old "learner's own" sentinel),
  // and the refusal says how to get the learner's own.
  Config d = parse_config("[train]\nalgo = \"centralized\"\n", "own.toml");
  EXPECT_EQ(member_count(d.train), 1);
  EXPECT_EQ(update_period(d.train), 24);
  const std::string zero =
      message([&] { parse_config("[train]\nalgo = \"centralized\"\nmembers = 0\n", "zero.toml"); });
  EXPECT_NE(zero.find("train.members = 0 is out of range: expected an integer in [1, 4] (leave the "
                      "key out for the learner's own value)"),
            std::string::npos)
      << zero;
  EXPECT_NE(message([&] { apply_override(d, "train.update_every=0"); }).find("train.update_every"),
            std::string::npos);
  EXPECT_NE(message([&] { apply_override(d, "train.members=-1"); }).find("train.members"),
            std::string::npos);
}

TEST(Config, PrioritizedReplayCountsItsSumTreeAndExcludesStallReplay) {
  Config c;
  c.train.ensemble = 1;  // priorities are one network's (the homogeneous learner's own is 2)
  const int64_t plain = replay_memory_bytes(c.train);
  c.train.priority = 0.6;
  EXPECT_EQ(replay_memory_bytes(c.train), plain + c.train.replay_size * 32 * member_count(c.train));
  EXPECT_NO_THROW(validate(c));
  c.train.stall_replay = 0.1;
  const std::string m = message([&] { validate(c); });
  EXPECT_NE(m.find("train.priority = 0.6 and train.stall_replay = 0.1 are both on"),
            std::string::npos)
      << m;
  EXPECT_EQ(m.find('\n'), std::string::npos) << m;
  c.train.priority = 0;
  EXPECT_EQ(message([&] { validate(c); }), "");
}

TEST(Config, AnEnsembleIsRefusedWithPrioritiesOrTooManyNetworks) {
  Config c;
  c.train.ensemble = 2;
  EXPECT_EQ(message([&] { validate(c); }), "");
  c.train.priority = 0.6;
  std::string m = message([&] { validate(c); });
  EXPECT_NE(m.find("train.priority = 0.6 with train.ensemble = 2"), std::string::npos) << m;
  EXPECT_EQ(m.find('\n'), std::string::npos) << m;
  c.train.priority = 0;
  c.train.members = 4;
  c.train.ensemble = 3;
  m = message([&] { validate(c); });
  EXPECT_NE(m.find("train.ensemble = 3 with train.members = 4 is 12 networks per robot"),
            std::string::npos)
      << m;
  EXPECT_EQ(m.find('\n'), std::string::npos) << m;
  c.train.ensemble = 2;
  EXPECT_EQ(message([&] { validate(c); }), "");
  EXPECT_NE(message([&] { apply_override(c, "train.ensemble=5"); }).find("train.ensemble"),
            std::string::npos);
  // Two learner threads keep two cores busy per member only with several networks.
  Config one;
  one.train.members = 1;
  one.train.ensemble = 1;
  one.train.learner_threads = 2;
  EXPECT_EQ(training_threads(one.train), 1);
  one.train.ensemble = 2;
  EXPECT_EQ(training_threads(one.train), 2);
  one.train.learner_threads = 1;
  EXPECT_EQ(training_threads(one.train), 1);
}

TEST(Config, TheTwoMillionProfileIsOneTrainingOfTwoNetworksOnBothCores) {
  for (Algo algo : {Algo::Homogeneous, Algo::Heterogeneous, Algo::Centralized}) {
    Config c = load_config(std::string(RODCARRY_SOURCE_DIR) + "/assets/config/two-million.toml");
    c.train.algo = algo;
    EXPECT_NO_THROW(validate(c)) << name_of(algo);
    EXPECT_EQ(member_count(c.train) * c.train.steps, 2000000) << name_of(algo);
    EXPECT_EQ(c.train.ensemble, 2);
    EXPECT_EQ(training_threads(c.train), 2) << name_of(algo);  // both cores, no more
    // final/'s older networks are a checkpoint's: the lag falls on one.
    EXPECT_EQ((c.train.steps - c.train.ensemble_lag) % c.train.checkpoint_every, 0);
    EXPECT_EQ(c.train.mirror, std::optional<bool>(true));
    // For the homogeneous and centralized learners it is their own profile
    // cut to 2 M interactions.
    if (algo != Algo::Heterogeneous) {
      Config own;
      own.train.algo = algo;
      own.train.steps = 2000000;
      EXPECT_TRUE(config_differences(c, own).empty()) << name_of(algo);
    }
  }
}

TEST(Config, AnEnsembleLagLongerThanTheRunIsAccepted) {
  Config c;  // the default: a 750 k lag, so a short run has no checkpoint that old
  EXPECT_EQ(resolved(c).train.ensemble_lag, 750000);
  c.train.steps = 100000;
  EXPECT_NO_THROW(
      validate(c));  // the run ends with the final network alone, and says so (test_trainer)
}

TEST(Config, ARunFileWithoutAKeyGetsItsLegacyValueAUserFileItsDefault) {
  // A run directory's config.toml written before train.ensemble_lag existed:
  // its final/ is the network alone, so it reads as lag 0. The same text as a
  // user's config file gets the default.
  Config now;
  now.train.steps = 2000000;
  const std::string full = to_toml(now);
  auto without = [](const std::string& text,
                    const std::string& key) {  // text without the line "key = ..."
    std::istringstream in(text);
    std::string out, line;
    while (std::getline(in, line))
      if (line.rfind(key + " = ", 0) != 0) out += line + "\n";
    return out;
  };
  const std::string old = without(full, "ensemble_lag");
  ASSERT_NE(old, full);
  EXPECT_EQ(parse_run_config(old, "old run").train.ensemble_lag, 0);
  EXPECT_EQ(parse_run_config(old, "old run").train.steps, 2000000);
  EXPECT_EQ(resolved(parse_config(old, "user")).train.ensemble_lag,
            learner_defaults(Algo::Homogeneous).ensemble_lag);
  // Older still: before start distributions and the averaged model.
  const std::string older = without(without(full, "starts"), "average_over");
  const Config o2 = parse_run_config(older, "older run");
  EXPECT_EQ(o2.train.starts, StartDistribution::Paper);
  EXPECT_EQ(o2.train.average_over, 0);
  EXPECT_EQ(parse_config(older, "user").train.starts, StartDistribution::Any);
  // Today's fully resolved file reads back as itself.
  EXPECT_TRUE(config_differences(parse_run_config(to_toml(now), "now"), now).empty());
  // A key with no known legacy value, missing: refused, naming it.
  try {
    parse_run_config(without(full, "gamma"), "run");
    FAIL() << "a run file without train.gamma accepted";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("train.gamma is missing"), std::string::npos) << m;
    EXPECT_EQ(m.find('\n'), std::string::npos) << m;
  }
  EXPECT_EQ(parse_config(without(full, "gamma"), "user").train.gamma, Config{}.train.gamma);
  // A run file is checked like any other.
  EXPECT_THROW(parse_run_config(full + "[nonsense]\n", "bad run"), InputError);
}

TEST(Config, ATableWhereAValueBelongsOrUnderNoKeyIsRefused) {
  for (const char* text :
       {"[train.ensemble_lag]\n", "[train.bogus]\n", "[nonsense]\n", "train = 3\n"}) {
    try {
      parse_config(text, "t");
      FAIL() << text << " accepted";
    } catch (const InputError& e) {
      const std::string m = e.what();
      EXPECT_EQ(m.find('\n'), std::string::npos) << m;
    }
  }
  EXPECT_NO_THROW(parse_config("[train]\n[task]\n", "t"));  // empty tables of real keys are fine
  try {
    parse_config("[train]\nensemble_lag = \"2000\"\n", "t");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("ensemble_lag = '2000' has the wrong type"),
              std::string::npos)
        << e.what();
  }
}

// config --reference shows each learner's real value of the keys that
// depend on the learner, never the unset sentinel.
TEST(Config, ReferenceShowsEachLearnersOwnValues) {
  const std::string ref = config_reference();
  EXPECT_NE(ref.find("| `train.members` | `1` homogeneous, `3` heterogeneous, `1` centralized |"),
            std::string::npos)
      << ref;
  EXPECT_NE(ref.find("| `train.mirror` | `true` homogeneous, `false` heterogeneous, `true` "
                     "centralized |"),
            std::string::npos);
  EXPECT_NE(ref.find("| `train.ensemble_lag` | `750000` homogeneous, `1000000` heterogeneous, "
                     "`750000` centralized |"),
            std::string::npos);
  EXPECT_NE(
      ref.find("| `train.update_every` | `16` homogeneous, `16` heterogeneous, `24` centralized |"),
      std::string::npos);
  EXPECT_EQ(ref.find("learner's own"), std::string::npos);
  EXPECT_EQ(ref.find("| `train.members` | `0`"), std::string::npos);
  for (int a = 0; a < 3; ++a) {
    Config c;
    c.train.algo = Algo(a);
    const Config r = resolved(c);
    EXPECT_EQ(r.train.members, learner_defaults(Algo(a)).members);
    EXPECT_EQ(r.train.update_every, learner_defaults(Algo(a)).update_every);
    // What `rodcarry config` prints parses back to the same run.
    EXPECT_TRUE(config_differences(parse_config(to_toml(r), "printed"), c).empty());
  }
}

// Each learner's profile (LearnerDefaults): a key left out takes the
// learner's own value, whichever way the learner is named; a key given keeps
// its value, also one that equals another learner's or means "off".
TEST(Config, EachLearnersProfileFillsTheKeysLeftOut) {
  for (const char* algo : {"homogeneous", "centralized"}) {
    const Config c = parse_config("[train]\nalgo = \"" + std::string(algo) + "\"\n", "t");
    const TrainConfig t = resolved(c).train;
    EXPECT_EQ(t.members, 1) << algo;
    EXPECT_EQ(t.ensemble, 2) << algo;
    EXPECT_EQ(t.learner_threads, 2) << algo;
    EXPECT_EQ(t.mirror, std::optional<bool>(true)) << algo;
    EXPECT_EQ(t.checkpoint_every, 250000) << algo;
    EXPECT_EQ(t.ensemble_lag, 750000) << algo;
    EXPECT_EQ(training_threads(c.train), 2) << algo;  // both cores
  }
  EXPECT_EQ(resolved(Config{}).train.ensemble, 2);  // Config{} is homogeneous
  const TrainConfig het = resolved(parse_config("[train]\nalgo = \"heterogeneous\"\n", "t")).train;
  EXPECT_EQ(het.members, 3);
  EXPECT_EQ(het.ensemble, 1);
  EXPECT_EQ(het.learner_threads, 1);
  EXPECT_EQ(het.mirror, std::optional<bool>(false));
  EXPECT_EQ(het.checkpoint_every, 1000000);
  EXPECT_EQ(het.ensemble_lag, 1000000);
  const TrainConfig given =
      resolved(parse_config("[train]\nmirror = false\nensemble = 1\nensemble_lag = 0\n"
                            "checkpoint_every = 1000000\nlearner_threads = 1\n",
                            "t"))
          .train;
  EXPECT_EQ(given.mirror, std::optional<bool>(false));
  EXPECT_EQ(given.ensemble, 1);
  EXPECT_EQ(given.ensemble_lag, 0);  // 0 is a value (off), not "the learner's own"
  EXPECT_EQ(given.checkpoint_every, 1000000);
  EXPECT_EQ(given.learner_threads, 1);
  // The unset marker cannot be written.
  Config c;
  for (const char* set : {"train.ensemble=0", "train.learner_threads=0", "train.checkpoint_every=0",
                          "train.ensemble_lag=-1"}) {
    const std::string m = message([&] { apply_override(c, set); });
    EXPECT_NE(m.find("is out of range"), std::string::npos) << set << ": " << m;
    EXPECT_NE(m.find("leave the key out for the learner's own value"), std::string::npos) << m;
  }
  // Cross-key checks see the learner's values: the homogeneous and
  // centralized learners' two networks share a memory, so prioritized replay
  // is refused for them, and accepted for the heterogeneous one's.
  c.train.priority = 0.6;
  EXPECT_NE(message([&] { validate(c); }).find("train.priority = 0.6 with train.ensemble = 2"),
            std::string::npos);
  c.train.algo = Algo::Centralized;
  EXPECT_NE(message([&] { validate(c); }).find("train.priority = 0.6 with train.ensemble = 2"),
            std::string::npos);
  c.train.algo = Algo::Heterogeneous;
  EXPECT_EQ(message([&] { validate(c); }), "");
}

namespace {
std::string validate_refusal(const std::vector<std::string>& sets) {
  Config c;
  try {
    for (const auto& s : sets) apply_override(c, s);
    validate(c);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(Config, AnImpossibleTaskIsRefusedNamingTheKeys) {
  // A 2 m robot cannot pass a 0.6 m door.
  const std::string door = validate_refusal({"task.robot_radius=1", "task.door_width=0.6"});
  EXPECT_NE(door.find("task.robot_radius = 1"), std::string::npos) << door;
  EXPECT_NE(door.find("task.door_width = 0.6"), std::string::npos) << door;
  // Two robots of 0.3 m radius 0.5 m apart overlap.
  const std::string rod = validate_refusal({"task.robot_radius=0.3", "task.rod_length=0.5"});
  EXPECT_NE(rod.find("task.rod_length = 0.5"), std::string::npos) << rod;
  EXPECT_EQ(validate_refusal({"task.robot_radius=0.29", "task.door_width=0.6"}), "");
}

TEST(Config, TrainingStartsThatCannotBeDrawnAreRefused) {
  // Tight starts need a robot within 0.5 m of a wall; a clearance of 0.7 keeps it out.
  const std::string tight =
      validate_refusal({"train.tight_starts=0.2", "task.start_clearance=0.7"});
  EXPECT_NE(tight.find("train.tight_starts"), std::string::npos) << tight;
  EXPECT_NE(tight.find("task.start_clearance = 0.7"), std::string::npos) << tight;
  const std::string main = validate_refusal({"train.starts=tight", "task.start_clearance=0.5"});
  EXPECT_NE(main.find("train.starts = tight"), std::string::npos) << main;
  // Door starts within 0.5 m of the south wall cannot hold a robot 0.25 m
  // wide kept 0.4 m from it.
  const std::string door =
      validate_refusal({"task.start_clearance=0.4", "train.door_start_depth=0.5"});
  EXPECT_NE(door.find("train.door_start_depth = 0.5"), std::string::npos) << door;
  // Without tight starts the same clearance is fine.
  EXPECT_EQ(validate_refusal({"task.start_clearance=0.7"}), "");
}
