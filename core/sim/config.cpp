#include "core/sim/config.h"

#include <toml++/toml.h>
#include <unistd.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <set>
#include <sstream>
#include <variant>

#include "core/sim/env.h"
#include "core/sim/error.h"
#include "core/sim/files.h"
#include "core/sim/learner_layout.h"
#include "core/sim/parse.h"
#include "core/sim/starts.h"

namespace rodcarry {
namespace {

// A named choice (an enum) of the schema, read and written through its names.
struct EnumRef {
  std::function<size_t()> get;
  std::function<void(size_t)> set;
  std::vector<std::string> names;
};

// One key of the schema. `min`/`max` bound numbers. The pointer aims into the
// Config the schema was built for.
struct Field {
  std::string key;
  std::variant<double*, int*, int64_t*, bool*, std::optional<bool>*, EnumRef> value;
  double min = 0, max = 0;
  std::string doc;
  bool learners_own = false;  // unset by default (LearnerDefaults): the learner's own value
  int64_t unset_value = kLearnersOwn;  // what a learners_own number holds while unset
};

// A learner-dependent key left unset (its value is the learner's own).
bool unset(const Field& f) {
  if (!f.learners_own) return false;
  if (auto i = std::get_if<int*>(&f.value)) return **i == f.unset_value;
  if (auto l = std::get_if<int64_t*>(&f.value)) return **l == f.unset_value;
  if (auto b = std::get_if<std::optional<bool>*>(&f.value)) return !**b;
  return false;
}

// A yes/no key: a bool, or a learner-dependent one that may be unset.
bool is_flag(const Field& f) {
  return std::holds_alternative<bool*>(f.value) ||
         std::holds_alternative<std::optional<bool>*>(f.value);
}
void set_flag(Field& f, bool v) {
  if (auto b = std::get_if<bool*>(&f.value))
    **b = v;
  else
    *std::get<std::optional<bool>*>(f.value) = v;
}

template <class E>
EnumRef enum_ref(E* e) {
  return {[e] { return size_t(*e); }, [e](size_t i) { *e = E(i); }, names_vector<E>()};
}

std::vector<Field> schema(Config& c) {
  TaskConfig& t = c.task;
  TrainConfig& r = c.train;
  auto num = [](std::string key, auto* v, double lo, double hi, std::string doc) {
    Field f;
    f.key = std::move(key);
    f.value = v;
    f.min = lo;
    f.max = hi;
    f.doc = std::move(doc);
    return f;
  };
  auto own = [](Field f, int64_t unset_value = kLearnersOwn) {
    f.learners_own = true;
    f.unset_value = unset_value;
    return f;
  };
  auto flag = [](std::string key, auto* v, std::string doc) {
    Field f;
    f.key = std::move(key);
    f.value = v;
    f.doc = std::move(doc);
    return f;
  };
  auto choice = [](std::string key, auto* v, std::string doc) {
    Field f;
    f.key = std::move(key);
    f.value = enum_ref(v);
    f.doc = std::move(doc);
    return f;
  };
  return {
      num("task.room_half_size", &t.room_half_size, 3.0, 20.0,
          "half the interior side of the square room (m)"),
      num("task.wall_thickness", &t.wall_thickness, 0.2, 5.0, "wall thickness (m)"),
      num("task.door_width", &t.door_width, 0.6, 8.0,
          "doorway width in the south wall, centred at x = 0 (m)"),
      num("task.robot_radius", &t.robot_radius, 0.05, 1.0, "robot chassis disc radius (m)"),
      num("task.robot_mass", &t.robot_mass, 0.1, 100.0, "total robot mass (kg)"),
      num("task.wheel_radius", &t.wheel_radius, 0.01, 0.5, "drive wheel radius (m)"),
      num("task.wheel_separation", &t.wheel_separation, 0.05, 1.0,
          "distance between the two drive wheels (m)"),
      num("task.wheel_torque_limit", &t.wheel_torque_limit, 0.01, 100.0,
          "torque limit per wheel (N·m); the wheel force is at most this / wheel_radius"),
      num("task.lateral_friction", &t.lateral_friction, 0.0, 10.0,
          "friction coefficient bounding the sideways no-slip impulse"),
      num("task.rod_length", &t.rod_length, 0.5, 8.0, "rod length between robot centres (m)"),
      num("task.rod_radius", &t.rod_radius, 0.005, 0.2, "rod half thickness (m)"),
      num("task.rod_mass", &t.rod_mass, 0.001, 10.0, "rod mass (kg)"),
      num("task.linear_speed", &t.linear_speed, 0.1, 5.0,
          "forward speed commanded by an action (m/s)"),
      num("task.turn_rate", &t.turn_rate, 0.1, 6.0, "turn rate commanded by an action (rad/s)"),
      num("task.control_period", &t.control_period, 0.005, 0.5, "seconds per environment step"),
      num("task.substeps", &t.substeps, 1, 50, "physics sub-steps per environment step"),
      num("task.velocity_iterations", &t.velocity_iterations, 1, 100,
          "Box2D velocity iterations per sub-step"),
      num("task.position_iterations", &t.position_iterations, 1, 100,
          "Box2D position iterations per sub-step"),
      num("task.horizon", &t.horizon, 1, 1000000, "steps per episode before truncation"),
      num("task.start_clearance", &t.start_clearance, 0.0, 2.0,
          "minimum gap between a robot disc and any wall in a start (m)"),
      choice("task.reward", &t.reward,
             "reward form: dense (+400 / -100 / -0.1) or sparse (1 on success, else 0)"),
      num("task.reward_success", &t.reward_success, -1e6, 1e6,
          "dense reward when both robots are out of the room"),
      num("task.reward_wall", &t.reward_wall, -1e6, 1e6,
          "dense reward when a robot touches a wall or door jamb"),
      num("task.reward_step", &t.reward_step, -1e6, 1e6, "dense reward on every other step"),
      choice("train.algo", &r.algo,
             "learner: one shared network, one network per robot, or one over 16 joint actions"),
      num("train.num_envs", &r.num_envs, 1, 1024, "environments stepped together"),
      num("train.steps", &r.steps, 1, double(kMaxInteractions),
          "interactions (env time steps) to train for, when train.episodes is 0"),
      num("train.episodes", &r.episodes, 0, 1e9,
          "episodes to train for instead of steps (0: use train.steps)"),
      num("train.batch", &r.batch, 1, 65536, "transitions per gradient update"),
      own(num("train.update_every", &r.update_every, 1, 100000,
              "interactions per gradient update")),
      num("train.heterogeneous_update_every", &r.heterogeneous_update_every, 0, 100000,
          "heterogeneous: interactions per gradient update of each robot's network, in place of "
          "train.update_every "
          "(0: train.update_every)"),
      num("train.replay_size", &r.replay_size, 1000, 1e8, "replay memory capacity (per memory)"),
      num("train.learning_starts", &r.learning_starts, 1, 1e9,
          "transitions stored before the first update"),
      num("train.gamma", &r.gamma, 0.0, 1.0, "discount rate"),
      num("train.lr", &r.lr, 1e-7, 1.0, "Adam learning rate at the start of training"),
      num("train.lr_end", &r.lr_end, 1e-7, 1.0,
          "Adam learning rate at train.steps interactions, reached linearly from train.lr"),
      num("train.n_step", &r.n_step, 1, 100, "n-step returns (1 = the paper's one-step target)"),
      choice("train.input", &r.input,
             "what the Q-network's first layer sees: the raw observation, or each of its three "
             "angles as (cos, sin), "
             "which removes the jump at ±π (21 inputs)"),
      choice("train.head", &r.head,
             "the Q-network's output: one linear layer giving each action's value, or the dueling "
             "form, a state value V "
             "and an advantage A per action from the same hidden layers, Q = V + A - mean A"),
      num("train.hidden", &r.hidden, 8, 4096,
          "width of both of the Q-network's hidden layers (the 256 x 256 layer is most of an "
          "update's cost)"),
      own(num("train.ensemble", &r.ensemble, 1, 4,
              "networks learning side by side from each replay memory, each with its own initial "
              "weights, batches, target and optimizer; the robots act, and the model decides, on "
              "their mean Q (train.ensemble times the updates; train.learner_threads = 2 runs them "
              "on two threads)")),
      choice("train.loss", &r.loss, "TD loss"),
      choice("train.target", &r.target,
             "target network: soft update every step, or a hard copy every train.target_period "
             "updates"),
      num("train.tau", &r.tau, 1e-6, 1.0, "Polyak factor per update"),
      num("train.target_period", &r.target_period, 1, 10000000,
          "updates between hard target copies"),
      num("train.eps_start", &r.eps_start, 0.0, 1.0, "initial exploration ε"),
      num("train.eps_end", &r.eps_end, 0.0, 1.0, "final exploration ε"),
      num("train.warmup_episodes", &r.warmup_episodes, 0, 10000000,
          "episodes of purely random actions before learning"),
      num("train.eps_decay_episodes", &r.eps_decay_episodes, 1, 10000000,
          "episodes of linear ε decay after the warm-up"),
      num("train.greedy_envs", &r.greedy_envs, 0, 1024,
          "the last this many envs act greedily (ε = 0) once ε has decayed, so the greedy policy's "
          "dead ends are learned"),
      num("train.stall_replay", &r.stall_replay, 0.0, 0.9,
          "share of each batch drawn from the marked transitions, the last train.stall_steps of "
          "every episode that "
          "timed out (the policy stalled), so that its cycles are learned away (0: uniform "
          "batches)"),
      num("train.stall_steps", &r.stall_steps, 1, 100000,
          "how many of a timed-out episode's last transitions (per robot) are marked"),
      own(flag(
          "train.mirror", &r.mirror,
          "every transition is stored again as its mirror image about x = 0 (the room, the door "
          "and the rewards are symmetric): x → −x, each angle θ → π − θ, x-velocities and turn "
          "rates negated, left and right turns swapped; twice the transitions per interaction")),
      num("train.priority", &r.priority, 0.0, 1.0,
          "prioritized replay: a transition is drawn with probability proportional to (its "
          "absolute TD error + 0.001)^this, "
          "new ones at the highest priority so far, and its loss weighted by importance sampling "
          "(0: uniform batches)"),
      num("train.priority_beta", &r.priority_beta, 0.0, 1.0,
          "prioritized replay's importance-sampling exponent at the start; it rises linearly to 1 "
          "at train.steps"),
      num("train.shaping", &r.shaping, 0.0, 1000.0,
          "scale k of the team potential Φ = -k·(d1 + d2), d = a robot's distance to go through "
          "the door; 0 = off"),
      num("train.reward_scale", &r.reward_scale, 1e-6, 1e6,
          "factor on every reward (and Φ) the learner sees; Q-values are shown divided by it, on "
          "the paper's scale"),
      num("train.demo_envs", &r.demo_envs, 0, 1024,
          "how many of the envs the scripted controller drives, filling the replay memory with "
          "demonstrations"),
      num("train.demo_steps", &r.demo_steps, 0, double(kMaxInteractions),
          "interactions during which those envs demonstrate (0: never)"),
      num("train.average_over", &r.average_over, 0, double(kMaxInteractions),
          "the saved model is an exponential moving average of the online network's weights over "
          "about this many "
          "interactions (0: the online network itself)"),
      own(num("train.ensemble_lag", &r.ensemble_lag, 0, double(kMaxInteractions),
              "final/ is the ensemble of the final network (train.ensemble's networks) and the "
              "newest checkpoint's at least this many "
              "interactions older (their mean Q decides; docs/learning.md); 0, or a run too short "
              "to have a checkpoint that old: the final network alone"),
          kLagOwn),
      choice("train.starts", &r.starts,
             "start distribution of training episodes and validation runs (docs/design.md §3)"),
      num("train.paper_starts", &r.paper_starts, 0.0, 1.0,
          "share of training episodes drawn from the paper distribution instead of train.starts"),
      num("train.tight_starts", &r.tight_starts, 0.0, 1.0,
          "share of training episodes drawn from the tight distribution (a robot disc within 0.5 m "
          "of a wall, a "
          "corner or a door jamb) instead of train.starts; train.paper_starts + train.tight_starts "
          "is at most 1"),
      num("train.door_starts", &r.door_starts, 0.0, 1.0,
          "share of training episodes whose start is drawn near the south wall (the door side) "
          "instead of uniformly"),
      num("train.door_start_depth", &r.door_start_depth, 0.5, 40.0,
          "those starts have the rod centre within this distance of the south wall's inner face "
          "(m)"),
      own(num("train.checkpoint_every", &r.checkpoint_every, 1000, double(kMaxInteractions),
              "interactions between checkpoints")),
      flag("train.save_memory", &r.save_memory,
           "the newest checkpoint holds the replay memory (train.replay_size × 160 bytes per "
           "memory), so a resume "
           "continues exactly as if never interrupted; false: a resume refills the memory"),
      num("train.torch_threads", &r.torch_threads, 1, 64, "LibTorch intra-op threads"),
      own(num(
          "train.learner_threads", &r.learner_threads, 1, 2,
          "2 runs a training's networks (a heterogeneous learner's two robots', or "
          "train.ensemble's; forward passes and updates) on two threads; the numbers are the same "
          "as with 1")),
      own(num("train.members", &r.members, 1, 4,
              "independent trainings in the run, "
              "seeded from its seed (the first with the seed itself), stepped side by "
              "side on one thread each; its models (final/, best/, every checkpoint's) are their "
              "ensemble (docs/design.md §7)")),
      num("train.select_every", &r.select_every, 0, double(kMaxInteractions),
          "interactions between greedy validation runs; the best model so far is kept in best/ (0: "
          "off)"),
      num("train.select_trials", &r.select_trials, 1, 100000, "trials per validation run"),
      num("train.select_seed", &r.select_seed, 0, 1e15,
          "seed of the validation starts (keep it apart from the seeds used to report success)"),
  };
}

std::string format_double(double v) {
  char buf[64];
  auto res = std::to_chars(buf, buf + sizeof buf, v);
  std::string s(buf, res.ptr);
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";  // keep it a TOML float
  return s;
}

std::string accepted(const Field& f) {
  if (auto e = std::get_if<EnumRef>(&f.value)) {
    std::string out = "one of";
    for (size_t i = 0; i < e->names.size(); ++i) out += (i ? ", " : " ") + e->names[i];
    return out;
  }
  if (is_flag(f)) return "true or false";
  const char* kind = std::holds_alternative<double*>(f.value) ? "a number" : "an integer";
  auto bound = [](double v) {
    if (v == std::floor(v) && std::abs(v) < 1e15) return std::to_string(static_cast<long long>(v));
    return format_double(v);
  };
  return std::string(kind) + " in [" + bound(f.min) + ", " + bound(f.max) + "]";
}

std::string current(const Field& f) {
  struct V {
    std::string operator()(double* d) const { return format_double(*d); }
    std::string operator()(int* i) const { return std::to_string(*i); }
    std::string operator()(const EnumRef& e) const { return "\"" + e.names[e.get()] + "\""; }
    std::string operator()(bool* b) const { return *b ? "true" : "false"; }
    std::string operator()(std::optional<bool>* b) const {
      return !*b ? "(the learner's own)" : **b ? "true" : "false";
    }
    std::string operator()(int64_t* i) const { return std::to_string(*i); }
  };
  return std::visit(V{}, f.value);
}

// `given`: the value was written by the user (a file or --set), so a
// learner-dependent key may not be left unset through it.
void check_range(const Field& f, const std::string& where, bool given) {
  auto bad = [&](const std::string& got) {
    throw InputError(where + f.key + " = " + got + " is out of range: expected " + accepted(f) +
                     (f.learners_own ? " (leave the key out for the learner's own value)" : ""));
  };
  if (!given && unset(f)) return;
  if (auto d = std::get_if<double*>(&f.value)) {
    if (!std::isfinite(**d) || **d < f.min || **d > f.max) bad(format_double(**d));
  } else if (auto i = std::get_if<int*>(&f.value)) {
    if (**i < f.min || **i > f.max) bad(std::to_string(**i));
  } else if (auto l = std::get_if<int64_t*>(&f.value)) {
    if (double(**l) < f.min || double(**l) > f.max) bad(std::to_string(**l));
  }
}

Field* find(std::vector<Field>& fields, const std::string& key) {
  for (auto& f : fields)
    if (f.key == key) return &f;
  return nullptr;
}

// Parses `text` into the field; returns false when it is not of the field's type.
bool parse_into(Field& f, const std::string& text) {
  if (auto d = std::get_if<double*>(&f.value)) {
    const auto v = parse_double(text);
    if (!v) return false;
    **d = *v;
  } else if (auto i = std::get_if<int*>(&f.value)) {
    const auto v = parse_integer<int>(text);
    if (!v) return false;
    **i = *v;
  } else if (auto l = std::get_if<int64_t*>(&f.value)) {
    const auto v = parse_integer<int64_t>(text);
    if (!v) return false;
    **l = *v;
  } else if (auto e = std::get_if<EnumRef>(&f.value)) {
    std::string v = text;
    if (v.size() >= 2 && v.front() == '"' && v.back() == '"') v = v.substr(1, v.size() - 2);
    bool found = false;
    for (size_t k = 0; k < e->names.size() && !found; ++k)
      if (e->names[k] == v) e->set(k), found = true;
    return found;
  } else if (is_flag(f)) {
    if (text != "true" && text != "false") return false;
    set_flag(f, text == "true");
  }
  return true;
}

// The TOML text of a value, for error messages.
std::string toml_text(const toml::node& node) {
  std::ostringstream os;
  node.visit([&](auto&& v) { os << v; });
  return os.str();
}

// Loads `node` (at dotted path `key`) into the fields; `seen` collects the
// keys it sets. A table where a key's value belongs, or a table no key is
// under, is an error, like an unknown key.
void load_node(std::vector<Field>& fields, const toml::node& node, const std::string& key,
               const std::string& where, std::set<std::string>& seen) {
  if (auto table = node.as_table()) {
    if (!key.empty()) {
      if (const Field* leaf = find(fields, key))
        throw InputError(where + key + " must be a value, not a table: expected " +
                         accepted(*leaf));
      const bool under = std::any_of(fields.begin(), fields.end(), [&](const Field& f) {
        return f.key.rfind(key + ".", 0) == 0;
      });
      if (!under)
        throw InputError(where + "unknown table '[" + key +
                         "]' (every key is listed in docs/config.md)");
    }
    for (auto&& [k, v] : *table) {
      std::string sub = key.empty() ? std::string(k.str()) : key + "." + std::string(k.str());
      load_node(fields, v, sub, where, seen);
    }
    return;
  }
  Field* f = find(fields, key);
  if (!f)
    throw InputError(where + "unknown key '" + key + "' (every key is listed in docs/config.md)");
  seen.insert(key);
  bool ok = true;
  if (auto d = std::get_if<double*>(&f->value)) {
    if (auto v = node.value<double>())
      **d = *v;
    else
      ok = false;
  } else if (auto i = std::get_if<int*>(&f->value)) {
    if (node.is_integer()) {
      int64_t v = *node.value<int64_t>();
      if (v < -2147483647LL || v > 2147483647LL)
        ok = false;
      else
        **i = static_cast<int>(v);
    } else {
      ok = false;
    }
  } else if (auto l = std::get_if<int64_t*>(&f->value)) {
    if (node.is_integer())
      **l = *node.value<int64_t>();
    else
      ok = false;
  } else if (auto e = std::get_if<EnumRef>(&f->value)) {
    ok = false;
    if (auto v = node.value<std::string>())
      for (size_t i = 0; i < e->names.size() && !ok; ++i)
        if (e->names[i] == *v) e->set(i), ok = true;
  } else if (is_flag(*f)) {
    if (node.is_boolean())
      set_flag(*f, *node.value<bool>());
    else
      ok = false;
  }
  if (!ok && std::holds_alternative<EnumRef>(f->value) && node.is_string())
    throw InputError(where + key + " = \"" + *node.value<std::string>() +
                     "\" is not accepted: expected " + accepted(*f));
  if (!ok)
    throw InputError(where + key + " = " + toml_text(node) + " has the wrong type: expected " +
                     accepted(*f));
  check_range(*f, where, true);
}

// A run file (a run directory's config.toml, a checkpoint's config) is
// written fully resolved, so a key it lacks was added after it was written.
// These are the keys added since run files existed, each with what runs did
// before it (its legacy value). A run file without any other key is refused:
// what that run did without it is not known.
struct Legacy {
  const char* key;
  const char* value;
};
constexpr Legacy kLegacy[] = {
    {"train.reward_scale", "1"},    // the learner saw the paper's rewards
    {"train.demo_envs", "0"},       // no demonstrations
    {"train.average_over", "0"},    // the saved model was the online network
    {"train.door_starts", "0"},     // no door-side training starts
    {"train.starts", "\"paper\""},  // training and validation on the paper's starts
    {"train.paper_starts", "0"},
    {"train.input", "\"raw\""},
    {"train.head", "\"plain\""},
    {"train.hidden", "256"},
    {"train.greedy_envs", "0"},
    {"train.save_memory", "false"},  // checkpoints held no replay memory
    {"train.learner_threads", "1"},  // (the numbers do not depend on it)
    {"train.tight_starts", "0"},
    {"train.ensemble_lag", "0"},                // final/ was the final network alone
    {"train.stall_replay", "0"},                // uniform batches
    {"train.stall_steps", "50"},                // (unused without train.stall_replay)
    {"train.mirror", "false"},                  // each transition stored once
    {"train.priority", "0"},                    // uniform batches
    {"train.priority_beta", "0.4"},             // (unused without train.priority)
    {"train.heterogeneous_update_every", "0"},  // train.update_every for every learner
    {"train.members", "1"},                     // one training
    {"train.ensemble", "1"},                    // one network per memory
};

toml::table parse_table(const std::string& text, const std::string& source) {
  try {
    return toml::parse(text, source);
  } catch (const toml::parse_error& e) {
    std::ostringstream os;
    os << "config " << source << ": " << e.description();
    if (e.source().begin.line) os << " (line " << e.source().begin.line << ")";
    throw InputError(os.str());
  }
}

constexpr int64_t kMaxConfigBytes = 1 << 20;

Config parse_over(const std::string& text, const std::string& source, bool run_file) {
  const toml::table table = parse_table(text, source);
  Config config;
  auto fields = schema(config);
  const std::string where = "config " + source + ": ";
  std::set<std::string> seen;
  load_node(fields, table, "", where, seen);
  if (run_file)
    for (Field& f : fields) {
      if (seen.count(f.key)) continue;
      const auto l = std::find_if(std::begin(kLegacy), std::end(kLegacy),
                                  [&](const Legacy& x) { return f.key == x.key; });
      if (l == std::end(kLegacy))
        throw InputError(
            where + f.key +
            " is missing: the run was written by an older rodcarry, from before a change " +
            "this one does not know how to undo; train it again");
      parse_into(f, l->value);
    }
  validate(config);
  return config;
}

}  // namespace

Config parse_config(const std::string& text, const std::string& source) {
  return parse_over(text, source, false);
}

Config parse_run_config(const std::string& text, const std::string& source) {
  return parse_over(text, source, true);
}

Config load_config(const std::string& path) {
  return parse_config(read_file(path, kMaxConfigBytes, "config"), path);
}

Config load_run_config(const std::string& path) {
  return parse_run_config(read_file(path, kMaxConfigBytes, "config"), path);
}

namespace {
// A config as compared: resolved, and without the key its learner does not
// read (train.heterogeneous_update_every outside the heterogeneous learner).
Config compared(const Config& c) {
  Config r = resolved(c);
  if (r.train.algo != Algo::Heterogeneous)
    r.train.heterogeneous_update_every = TrainConfig{}.heterogeneous_update_every;
  return r;
}
}  // namespace

std::vector<std::string> config_differences(const Config& a, const Config& b) {
  Config ca = compared(a), cb = compared(b);
  const auto fa = schema(ca), fb = schema(cb);
  std::vector<std::string> out;
  for (size_t i = 0; i < fa.size(); ++i)
    if (current(fa[i]) != current(fb[i]))
      out.push_back(fa[i].key + " = " + current(fa[i]) + " (was " + current(fb[i]) + ")");
  return out;
}

void apply_override(Config& config, const std::string& assignment) {
  auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0)
    throw InputError("--set " + assignment + ": expected key=value, for example task.horizon=500");
  std::string key = assignment.substr(0, eq), text = assignment.substr(eq + 1);
  Config trial = config;  // a refused override leaves `config` untouched
  auto fields = schema(trial);
  Field* f = find(fields, key);
  if (!f)
    throw InputError("--set " + assignment + ": unknown key '" + key +
                     "' (every key is listed in docs/config.md)");
  if (!parse_into(*f, text))
    throw InputError("--set " + assignment + ": '" + text + "' is not " + accepted(*f));
  check_range(*f, "--set ", true);
  config = trial;
}

void validate(const Config& given) {
  Config copy = given;
  for (const auto& f : schema(copy)) check_range(f, "config: ", false);
  const Config config = resolved(given);  // the checks below see the learner's own values
  const TaskConfig& t = config.task;
  if (t.door_width >= 2 * t.room_half_size)
    throw InputError("config: task.door_width = " + format_double(t.door_width) +
                     " must be narrower than the room (2 × task.room_half_size)");
  if (config.train.demo_envs >= config.train.num_envs)
    throw InputError(
        "config: train.demo_envs = " + std::to_string(config.train.demo_envs) +
        " must be less than train.num_envs = " + std::to_string(config.train.num_envs) +
        " (at least one env runs the learner)");
  if (config.train.greedy_envs + config.train.demo_envs > config.train.num_envs)
    throw InputError("config: train.greedy_envs = " + std::to_string(config.train.greedy_envs) +
                     " plus train.demo_envs is more than train.num_envs = " +
                     std::to_string(config.train.num_envs));
  if (member_count(config.train) > 1 && config.train.episodes > 0)
    throw InputError("config: train.episodes = " + std::to_string(config.train.episodes) +
                     " with train.members = " + std::to_string(member_count(config.train)) +
                     ": members end at different interaction counts, so a run of several is as "
                     "long as train.steps; "
                     "give train.steps (--steps), or train.members = 1");
  if (config.train.paper_starts + config.train.tight_starts > 1)
    throw InputError("config: train.tight_starts = " + format_double(config.train.tight_starts) +
                     " and train.paper_starts = " + format_double(config.train.paper_starts) +
                     " add up to more than 1: they are shares of the training episodes, and their "
                     "sum must be at most 1");
  if (config.train.priority > 0 && config.train.ensemble > 1)
    throw InputError("config: train.priority = " + format_double(config.train.priority) +
                     " with train.ensemble = " + std::to_string(config.train.ensemble) +
                     ": a memory's priorities are one network's TD errors; set train.priority "
                     "to 0 or train.ensemble to 1");
  if (member_count(config.train) * config.train.ensemble > 8)
    throw InputError("config: train.ensemble = " + std::to_string(config.train.ensemble) +
                     " with train.members = " + std::to_string(member_count(config.train)) +
                     " is " + std::to_string(member_count(config.train) * config.train.ensemble) +
                     " networks per robot, more than 8 (train.ensemble_lag may double them in "
                     "final/, and a model holds at most 16)");
  if (config.train.priority > 0 && config.train.stall_replay > 0)
    throw InputError("config: train.priority = " + format_double(config.train.priority) +
                     " and train.stall_replay = " + format_double(config.train.stall_replay) +
                     " are both on: a batch is either prioritized or partly drawn from the marked "
                     "steps; set one of them to 0");
  // A task no policy can solve: the robots cannot pass the door, or overlap each other.
  if (2 * t.robot_radius >= t.door_width)
    throw InputError(
        "config: task.robot_radius = " + format_double(t.robot_radius) + " makes a robot " +
        format_double(2 * t.robot_radius) +
        " m wide, which cannot pass through task.door_width = " + format_double(t.door_width) +
        " m: the door must be wider than a robot (2 × task.robot_radius)");
  if (t.rod_length <= 2 * t.robot_radius)
    throw InputError(
        "config: task.rod_length = " + format_double(t.rod_length) +
        " puts the two robots of task.robot_radius = " + format_double(t.robot_radius) +
        " into each other: the rod must be longer than 2 × task.robot_radius");
  if (t.rod_length + 2 * (t.robot_radius + t.start_clearance) >= 2 * t.room_half_size)
    throw InputError("config: task.rod_length = " + format_double(t.rod_length) +
                     " does not fit in the room with the robots and task.start_clearance");
  // Every start distribution training draws from must have starts to draw.
  {
    const TrainConfig& r = config.train;
    std::vector<std::pair<StartDistribution, std::string>> used = {
        {r.starts, "train.starts = " + std::string(name_of(r.starts))}};
    if (r.paper_starts > 0) used.push_back({StartDistribution::Paper, "train.paper_starts"});
    if (r.tight_starts > 0) used.push_back({StartDistribution::Tight, "train.tight_starts"});
    for (const auto& [d, key] : used) {
      auto why = start_distribution_problem(t, d);
      if (!why && r.door_starts > 0) why = start_distribution_problem(t, d, r.door_start_depth);
      if (why) throw InputError("config: " + key + ": " + *why);
    }
  }
  // The replay memories are allocated up front: refuse what cannot fit
  // (docs/design.md §7: at most half of the machine's physical memory).
  const double need = double(replay_memory_bytes(config.train)),
               limit = 0.5 * physical_memory_bytes();
  if (limit > 0 && need > limit) {
    char buf[256];
    std::snprintf(buf, sizeof buf,
                  "config: train.replay_size = %lld needs %.1f GB of replay memory (%d memor%s of "
                  "%d bytes per "
                  "transition), more than half of this machine's %.1f GB",
                  (long long)config.train.replay_size, need / 1e9,
                  network_count(config.train.algo) * member_count(config.train),
                  network_count(config.train.algo) * member_count(config.train) == 1 ? "y" : "ies",
                  slot_bytes(config.train), 2 * limit / 1e9);
    throw InputError(buf);
  }
}

// The sum tree has 2 × (capacity rounded up to a power of 2) doubles: at most 32 bytes a slot.
int slot_bytes(const TrainConfig& train) { return kSlotBytes + (train.priority > 0 ? 32 : 0); }

int64_t replay_memory_bytes(const TrainConfig& train) {
  return train.replay_size * network_count(train.algo) * member_count(train) * slot_bytes(train);
}

LearnerDefaults learner_defaults(Algo algo) {
  // members, update_every, ensemble, learner_threads, mirror, checkpoint_every, ensemble_lag
  switch (algo) {
    case Algo::Homogeneous:  // one training of two networks on both cores
      return {1, 16, 2, 2, true, 250000, 750000};
    case Algo::Heterogeneous:  // each robot's network every train.heterogeneous_update_every = 32
      return {3, 16, 1, 1, false, 1000000, 1000000};
    case Algo::Centralized:  // as homogeneous: one training of two networks, each every 24
      return {1, 24, 2, 2, true, 250000, 750000};
  }
  return {1, 16, 1, 1, false, 1000000, 1000000};
}

int member_count(const TrainConfig& train) {
  return train.members != kLearnersOwn ? train.members : learner_defaults(train.algo).members;
}

int update_every_of(const TrainConfig& train) {
  return train.update_every != kLearnersOwn ? train.update_every
                                            : learner_defaults(train.algo).update_every;
}

int update_period(const TrainConfig& train) {
  return train.algo == Algo::Heterogeneous && train.heterogeneous_update_every > 0
             ? train.heterogeneous_update_every
             : update_every_of(train);
}

TrainConfig resolved(TrainConfig train) {
  const LearnerDefaults own = learner_defaults(train.algo);
  train.members = member_count(train);
  train.update_every = update_every_of(train);
  if (train.ensemble == kLearnersOwn) train.ensemble = own.ensemble;
  if (train.learner_threads == kLearnersOwn) train.learner_threads = own.learner_threads;
  if (!train.mirror) train.mirror = own.mirror;
  if (train.checkpoint_every == kLearnersOwn) train.checkpoint_every = own.checkpoint_every;
  if (train.ensemble_lag == kLagOwn) train.ensemble_lag = own.ensemble_lag;
  return train;
}

Config resolved(Config config) {
  config.train = resolved(std::move(config.train));
  return config;
}

int training_threads(const TrainConfig& given) {
  const TrainConfig train = resolved(given);
  const bool several = train.algo == Algo::Heterogeneous || train.ensemble > 1;
  const int learners = several ? std::max(1, train.learner_threads) : 1;
  return member_count(train) * train.torch_threads * learners;
}

double physical_memory_bytes() {
  const long pages = sysconf(_SC_PHYS_PAGES), page = sysconf(_SC_PAGE_SIZE);
  return pages > 0 && page > 0 ? double(pages) * double(page) : 0.0;
}

std::string to_toml(const Config& config) {
  Config copy = resolved(config);  // every key with the value the learner uses
  std::ostringstream os;
  os << "# rodcarry configuration (fully resolved). Every key: docs/config.md\n";
  std::string section;
  for (const auto& f : schema(copy)) {
    auto dot = f.key.find('.');
    std::string sec = f.key.substr(0, dot), name = f.key.substr(dot + 1);
    if (sec != section) {
      os << (section.empty() ? "" : "\n") << "[" << sec << "]\n";
      section = sec;
    }
    os << name << " = " << current(f) << "  # " << f.doc << "\n";
  }
  return os.str();
}

std::string config_reference() {
  Config defaults;
  // Each learner's resolved defaults: a key whose default depends on the
  // learner shows each learner's value.
  Config by_algo[3];
  std::vector<Field> learner_fields[3];
  for (int a = 0; a < 3; ++a) {
    by_algo[a].train.algo = Algo(a);
    by_algo[a] = resolved(by_algo[a]);
    learner_fields[a] = schema(by_algo[a]);
  }
  std::ostringstream os;
  os << "| key | default | accepted | meaning |\n|---|---|---|---|\n";
  const auto fields = schema(defaults);
  for (size_t i = 0; i < fields.size(); ++i) {
    const Field& f = fields[i];
    std::string value = "`" + current(f) + "`";
    if (f.learners_own) {
      value.clear();
      for (int a = 0; a < 3; ++a)
        value += std::string(a ? ", " : "") + "`" + current(learner_fields[a][i]) + "` " +
                 name_of(Algo(a));
    }
    os << "| `" << f.key << "` | " << value << " | " << accepted(f) << " | " << f.doc << " |\n";
  }
  return os.str();
}

std::vector<std::string> config_keys() {
  Config defaults;
  std::vector<std::string> keys;
  for (const auto& f : schema(defaults)) keys.push_back(f.key);
  return keys;
}

}  // namespace rodcarry
