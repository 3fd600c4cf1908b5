#pragma once
// All tunable numbers of rodcarry, as plain structs with defaults. Loading,
// `--set key=value` overrides, validation and writing the resolved `config.toml`
// all go through one schema (config.cpp: `schema()`), so a key is declared once
// with its range and its one-line documentation.
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/sim/error.h"

namespace rodcarry {

// The named choices of the config, parsed once when a config is loaded. Their
// TOML and command-line spellings are the names in EnumNames below.
enum class Algo { Homogeneous, Heterogeneous, Centralized };
enum class RewardForm { Dense, Sparse };
enum class Loss { Huber, Mse };
enum class TargetUpdate { Polyak, Hard };
enum class StartDistribution { Paper, Any, Tight };  // docs/design.md §3, core/sim/starts.h
enum class InputEncoding {
  Raw,
  SinCos
};  // what the Q-network's first layer sees (docs/design.md §4)
enum class QHead {
  Plain,
  Dueling
};  // how the Q-network's last layer makes the values (docs/design.md §4)

template <class E>
struct EnumNames;
template <>
struct EnumNames<Algo> {
  static constexpr std::array<const char*, 3> names = {"homogeneous", "heterogeneous",
                                                       "centralized"};
};
template <>
struct EnumNames<RewardForm> {
  static constexpr std::array<const char*, 2> names = {"dense", "sparse"};
};
template <>
struct EnumNames<Loss> {
  static constexpr std::array<const char*, 2> names = {"huber", "mse"};
};
template <>
struct EnumNames<TargetUpdate> {
  static constexpr std::array<const char*, 2> names = {"polyak", "hard"};
};
template <>
struct EnumNames<InputEncoding> {
  static constexpr std::array<const char*, 2> names = {"raw", "sincos"};
};
template <>
struct EnumNames<QHead> {
  static constexpr std::array<const char*, 2> names = {"plain", "dueling"};
};
template <>
struct EnumNames<StartDistribution> {
  static constexpr std::array<const char*, 3> names = {"paper", "any", "tight"};
};

template <class E>
const char* name_of(E e) {
  return EnumNames<E>::names[size_t(e)];
}
template <class E>
std::optional<E> parse_name(std::string_view text) {
  for (size_t i = 0; i < EnumNames<E>::names.size(); ++i)
    if (text == EnumNames<E>::names[i]) return E(i);
  return std::nullopt;
}
// "a, b or c".
template <class E>
std::string names_list() {
  std::string out;
  const auto& n = EnumNames<E>::names;
  for (size_t i = 0; i < n.size(); ++i)
    out += (i == 0 ? "" : i + 1 == n.size() ? " or " : ", ") + std::string(n[i]);
  return out;
}
// The names as a vector (CLI11's IsMember, menus).
template <class E>
std::vector<std::string> names_vector() {
  return {EnumNames<E>::names.begin(), EnumNames<E>::names.end()};
}
// Parses or throws InputError "<what> <text>: expected a, b or c".
template <class E>
E parse_or_throw(const std::string& text, const std::string& what) {
  if (auto e = parse_name<E>(text)) return *e;
  throw InputError(what + " " + text + ": expected " + names_list<E>());
}

// Floats in one robot's observation (docs/design.md §2).
constexpr int kObsSize = 18;

// The largest interaction count any key or flag takes (train.steps and the
// intervals counted in interactions).
constexpr int64_t kMaxInteractions = 100000000000LL;

// The keys whose default depends on the learner: a config that leaves one
// unset (kLearnersOwn, kLagOwn, an empty train.mirror) takes the learner's
// own value (docs/learning.md, "Each learner's profile").
struct LearnerDefaults {
  int members;               // independent trainings in a run
  int update_every;          // interactions per gradient update
  int ensemble;              // networks per replay memory
  int learner_threads;       // threads a training's networks run on
  bool mirror;               // every transition also stored as its mirror image
  int64_t checkpoint_every;  // interactions between checkpoints
  int64_t ensemble_lag;      // final/ adds the checkpoint this much older
};
LearnerDefaults learner_defaults(Algo algo);
constexpr int kLearnersOwn = 0;  // a learner-dependent count not given
constexpr int64_t kLagOwn = -1;  // train.ensemble_lag not given (0 is a value: off)

// The task (docs/design.md §1–2). Geometry is in metres, the room interior is [-5, 5]².
struct TaskConfig {
  double room_half_size = 5.0;      // half the interior side of the square room
  double wall_thickness = 1.0;      // walls are this thick; outer faces at ±(half + thickness)
  double door_width = 2.0;          // doorway in the south wall, centred at x = 0
  double robot_radius = 0.25;       // chassis disc radius
  double robot_mass = 3.6;          // whole robot: chassis, wheels, caster and hat
  double wheel_radius = 0.09;       // drive wheel radius
  double wheel_separation = 0.25;   // distance between the two drive wheels
  double wheel_torque_limit = 1.0;  // N·m per wheel; bounds the tracking force
  double lateral_friction = 1.0;    // μ bounding the sideways (no-slip) friction impulse
  double rod_length = 2.0;          // between the two robot centres
  double rod_radius = 0.02;         // half thickness of the rod
  double rod_mass = 0.04;           // rod mass
  double linear_speed = 1.5;        // |v| commanded by every action
  double turn_rate = 1.0471975511965976;  // |ω| commanded by every action (π/3)
  double control_period = 0.05;           // seconds per environment step (20 Hz)
  int substeps = 10;                      // physics sub-steps per environment step (5 ms each)
  int velocity_iterations = 12;           // Box2D velocity solver iterations per sub-step
  int position_iterations = 6;            // Box2D position solver iterations per sub-step
  int horizon = 1000;                     // steps before truncation
  double start_clearance = 0.2;           // minimum gap between a robot disc and any wall at start
  RewardForm reward = RewardForm::Dense;  // dense (+400 / -100 / -0.1) or sparse (1 / 0)
  double reward_success = 400.0;          // dense reward when the assembly is out
  double reward_wall = -100.0;            // dense reward when a robot touches a wall
  double reward_step = -0.1;              // dense reward on every other step
};

// The learners (docs/design.md §4). Defaults are the fast profile; assets/config/paper.toml
// holds the paper's hyper-parameters. "Interactions" are environment time steps.
struct TrainConfig {
  Algo algo = Algo::Homogeneous;    // homogeneous | heterogeneous | centralized
  int num_envs = 16;                // environments stepped together
  int64_t steps = 3000000;          // interactions to train for (when episodes is 0)
  int64_t episodes = 0;             // episodes to train for instead (0: use steps)
  int batch = 256;                  // transitions per gradient update
  int update_every = kLearnersOwn;  // interactions per gradient update (unset: learner_defaults)
  int heterogeneous_update_every =
      32;                           // heterogeneous: per robot network instead (0: update_every)
  int64_t replay_size = 1000000;    // replay memory capacity (per memory)
  int64_t learning_starts = 10000;  // transitions stored before the first update
  double gamma = 0.995;             // discount
  double lr = 3e-4;                 // Adam learning rate at the start
  double lr_end = 1e-4;             // learning rate at train.steps (linear decay in between)
  int n_step = 5;                   // n-step returns (1 = the paper's one-step target)
  InputEncoding input = InputEncoding::Raw;  // raw 18 floats | sincos: each angle as (cos, sin)
  QHead head = QHead::Plain;  // plain: one linear layer | dueling: Q = V + A − mean A
  int hidden = 256;           // width of both hidden layers (the paper's 256)
  int ensemble =
      kLearnersOwn;         // networks per memory learning side by side; they act on their mean Q
  Loss loss = Loss::Huber;  // huber | mse
  TargetUpdate target = TargetUpdate::Polyak;  // polyak | hard
  double tau = 0.005;                          // Polyak factor per update
  int target_period = 8000;                    // updates between hard target copies
  double eps_start = 1.0;                      // initial exploration
  double eps_end = 0.05;                       // final exploration
  int warmup_episodes = 0;                     // episodes of purely random actions first
  int eps_decay_episodes = 1500;               // episodes of linear ε decay after warm-up
  int greedy_envs = 0;        // the last this many envs act greedily (ε = 0) once ε has decayed
  double stall_replay = 0.0;  // share of each batch drawn from the last steps of timed-out episodes
  int stall_steps = 50;       // those steps: the last this many of such an episode (per robot)
  std::optional<bool> mirror;  // every transition is stored again, mirrored about x = 0
  double priority = 0.0;       // prioritized replay exponent α (0: uniform batches)
  double priority_beta =
      0.4;                // importance-sampling exponent at the start, rising to 1 at train.steps
  double shaping = 10.0;  // scale of the team potential Φ = -scale·(d1 + d2); 0 = off
  double reward_scale =
      0.01;           // the learner sees reward · scale (and Φ · scale); Q is shown unscaled
  int demo_envs = 4;  // envs driven by the scripted controller (demonstrations)
  int64_t demo_steps = 500000;    // interactions during which those envs demonstrate
  int64_t average_over = 250000;  // interactions the saved model's weight average spans (0: off)
  int64_t ensemble_lag =
      kLagOwn;  // final/ also holds the newest checkpoint at least this much older (0: off)
  StartDistribution starts =
      StartDistribution::Any;  // of training and validation: paper | any | tight
  double paper_starts =
      0.3;  // share of training episodes drawn from the paper distribution instead
  double tight_starts =
      0.0;                   // share of training episodes drawn from the tight distribution instead
  double door_starts = 0.5;  // share of training episodes started near the south wall
  double door_start_depth =
      3.0;  // those starts: rod centre within this distance of the south wall (m)
  int64_t checkpoint_every = kLearnersOwn;  // interactions between checkpoints
  bool save_memory = true;                  // checkpoints hold the replay memory: a resume is exact
  int torch_threads = 1;                    // LibTorch intra-op threads
  int learner_threads = kLearnersOwn;       // 2: a training's several networks on two threads
  int members = kLearnersOwn;  // independent trainings, one thread each; final/ is their ensemble
  int64_t select_every = 250000;  // interactions between validation evaluations (0: off)
  int select_trials = 200;        // greedy trials per validation evaluation
  int64_t select_seed = 990001;   // seed of the validation starts (disjoint from eval's)
};

struct Config {
  TaskConfig task;
  TrainConfig train;
};

// Loads a TOML file over the defaults. Unknown keys, wrong types and values out
// of range throw InputError naming the file, the key and what is accepted.
Config load_config(const std::string& path);
// The same from TOML text (`source` names it in errors).
Config parse_config(const std::string& text, const std::string& source);
// A run's own record of its configuration (a run directory's config.toml, a
// checkpoint's trainer.json), written fully resolved: a key it lacks did not
// exist when it was written, so it takes the value that gives what runs did
// before the key (its legacy value, config.cpp kLegacy), not the default;
// a missing key with no known legacy value is an InputError.
Config load_run_config(const std::string& path);
Config parse_run_config(const std::string& text, const std::string& source);

// The keys whose values differ, as "key = value (was other)", in schema order,
// each config resolved first (a learner's own value is no difference), and
// train.heterogeneous_update_every left out unless the learner is heterogeneous.
std::vector<std::string> config_differences(const Config& now, const Config& before);

// Applies one `key=value` override (the form of `--set`).
void apply_override(Config& config, const std::string& assignment);

// Checks every field against its range (also run after load and overrides).
void validate(const Config& config);

// Bytes of one stored transition (s, a, G, s', discount; what a memory file
// holds per transition), of its slot in memory (with its one-byte mark flag),
// and of all replay memories of a config; validate() refuses more than half
// of physical memory.
constexpr int kTransitionBytes = 2 * kObsSize * 4 + 4 + 4 + 8;
constexpr int kSlotBytes = kTransitionBytes + 1;
// Bytes per stored transition, with prioritized replay's share of its sum tree.
int slot_bytes(const TrainConfig& train);
int64_t replay_memory_bytes(const TrainConfig& train);
// train.members and train.update_every as given, else the learner's own.
int member_count(const TrainConfig& train);
int update_every_of(const TrainConfig& train);
// The config with every learner-dependent key written out (LearnerDefaults),
// as a run records it (its config.toml) and a Trainer learns with it.
Config resolved(Config config);
TrainConfig resolved(TrainConfig train);
// Interactions per gradient update of each network: update_every_of, or
// for heterogeneous train.heterogeneous_update_every when that is set.
int update_period(const TrainConfig& train);
// The threads one training keeps busy: per member, train.torch_threads, times
// two for one of several networks (heterogeneous, or train.ensemble > 1) with
// train.learner_threads = 2.
int training_threads(const TrainConfig& train);
double physical_memory_bytes();

// The config fully resolved (resolved()) as TOML, every key with its comment.
std::string to_toml(const Config& config);

// Markdown table of every key: name, default, accepted values, meaning.
std::string config_reference();

// Every key of the schema, dotted ("task.horizon").
std::vector<std::string> config_keys();

}  // namespace rodcarry
