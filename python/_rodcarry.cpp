// The Python extension of rodcarry (docs/python.md): the task as a
// PettingZoo-style parallel environment, N of them vectorised, the trained
// models as policies, the evaluation protocol of `rodcarry eval` and the run
// directories. python/rodcarry/__init__.py wraps these classes with the
// Python conventions (spaces, agents, argument checks); everything that steps,
// draws or evaluates is the C++ of core/ and ui/.
#include <dlfcn.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <torch/torch.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <exception>
#include <mutex>
#include <random>
#include <thread>

#include "core/learn/model_file.h"
#include "core/learn/model_policy.h"
#include "core/sim/assets.h"
#include "core/sim/config.h"
#include "core/sim/env.h"
#include "core/sim/error.h"
#include "core/sim/evaluator.h"
#include "core/sim/files.h"
#include "core/sim/presets.h"
#include "core/sim/progress.h"
#include "core/sim/shaping.h"
#include "core/sim/starts.h"
#include "core/sim/vec_env.h"
#include "ui/offscreen.h"
#include "ui/scene_view.h"

namespace py = pybind11;
using namespace rodcarry;

namespace {

constexpr const char* kAgents[2] = {"robot_1", "robot_2"};

// ---------------------------------------------------------------- config

// A config from a TOML file (or the defaults) and `key=value` overrides.
Config make_config(const std::string& path, const std::vector<std::string>& sets) {
  Config c = path.empty() ? Config{} : load_config(path);
  for (const auto& s : sets) apply_override(c, s);
  validate(c);
  return c;
}

InitialCondition start_of(const std::array<double, 5>& p) {
  InitialCondition ic;
  ic.x = p[0];
  ic.y = p[1];
  ic.phi = p[2];
  ic.theta1 = p[3];
  ic.theta2 = p[4];
  return ic;
}

py::tuple pose_tuple(const InitialCondition& ic) {
  return py::make_tuple(ic.x, ic.y, ic.phi, ic.theta1, ic.theta2);
}

// A seed for an env that was never given one: from the operating system.
uint64_t entropy_seed() {
  std::random_device rd;
  return (uint64_t(rd()) << 32) ^ uint64_t(rd());
}

// The renderer's image (RGBA) as an H × W × 3 uint8 array.
py::array_t<uint8_t> rgb_array(const std::vector<uint8_t>& rgba, int w, int h) {
  py::array_t<uint8_t> out({h, w, 3});
  uint8_t* p = out.mutable_data();
  for (size_t i = 0, n = size_t(w) * size_t(h); i < n; ++i) {
    p[3 * i] = rgba[4 * i];
    p[3 * i + 1] = rgba[4 * i + 1];
    p[3 * i + 2] = rgba[4 * i + 2];
  }
  return out;
}

// A new dict with the same items (py::dict(d) would be the same object).
py::dict copy_dict(const py::dict& d) {
  return py::reinterpret_steal<py::dict>(PyDict_Copy(d.ptr()));
}

// ---------------------------------------------------------------- the parallel env

// One rod-carrying episode at a time (core/sim/env.h) with its own start
// stream; the Python class ParallelEnv adds the agents and the spaces.
class CoreEnv {
 public:
  CoreEnv(const Config& config, StartDistribution starts, int render_w, int render_h)
      : config_(config),
        starts_(starts),
        env_(std::make_unique<Env>(config.task, /*record_trajectory=*/true)),
        render_w_(render_w),
        render_h_(render_h) {}

  const Config& config() const { return config_; }
  StartDistribution starts() const { return starts_; }
  bool started() const { return started_; }
  bool done() const { return env_->done(); }
  int steps() const { return env_->steps(); }
  const Env& env() const { return *env_; }

  // A start drawn from the env's stream (reseeded when `seed` is given).
  InitialCondition draw(std::optional<uint64_t> seed) {
    if (seed) {
      rng_.reseed(*seed, 0x5eed);
      seeded_ = true;
    } else if (!seeded_) {
      rng_.reseed(entropy_seed(), 0x5eed);
      seeded_ = true;
    }
    return draw_start(config_.task, starts_, rng_);
  }
  void reseed_only(uint64_t seed) {
    rng_.reseed(seed, 0x5eed);
    seeded_ = true;
  }

  py::tuple reset(const InitialCondition& start) {
    env_->reset(start);  // InputError for an invalid start, the env untouched
    started_ = true;
    last_outcome_ = Outcome::Running;
    const auto obs = env_->observe();
    py::dict observations, infos;
    py::dict info;
    info["step"] = 0;
    info["outcome"] = "running";
    info["start"] = pose_tuple(start);
    add_potential(info, obs[0].data());
    for (int r = 0; r < 2; ++r) {
      observations[kAgents[r]] = obs_array(obs[size_t(r)]);
      py::dict mine = copy_dict(info);
      mine["distance_to_go"] = distance_to_go(config_.task, obs[size_t(r)][0], obs[size_t(r)][1]);
      infos[kAgents[r]] = mine;
    }
    return py::make_tuple(observations, infos);
  }

  py::tuple step(int a1, int a2) {
    if (!started_) throw std::logic_error("step() before reset(): call reset() first");
    if (env_->done())
      throw std::logic_error(
          "step() after the episode ended (agents is empty): call reset() to start another");
    const StepResult r = env_->step({a1, a2});
    last_outcome_ = r.info.outcome;
    py::dict observations, rewards, terminations, truncations, infos;
    py::dict info;
    info["step"] = env_->steps();
    info["outcome"] = outcome_name(r.info.outcome);
    const float rew = r.rewards[0];
    py::dict parts;
    parts["success"] = r.info.outcome == Outcome::Success ? rew : 0.f;
    parts["wall"] = r.info.outcome == Outcome::Wall ? rew : 0.f;
    parts["step"] =
        (r.info.outcome == Outcome::Running || r.info.outcome == Outcome::Timeout) ? rew : 0.f;
    info["reward_parts"] = parts;
    info["rod_contact"] = r.info.rod_contact;
    if (r.info.outcome == Outcome::Wall) {
      info["wall_robot"] = kAgents[r.info.wall_robot];
      info["wall"] = wall_name(r.info.wall);
    } else {
      info["wall_robot"] = py::none();
      info["wall"] = py::none();
    }
    add_potential(info, r.obs[0].data());
    for (int k = 0; k < 2; ++k) {
      const char* a = kAgents[k];
      observations[a] = obs_array(r.obs[size_t(k)]);
      rewards[a] = r.rewards[size_t(k)];
      terminations[a] = r.terminated;
      truncations[a] = r.truncated;
      py::dict mine = copy_dict(info);
      mine["reward_parts"] = copy_dict(parts);
      mine["distance_to_go"] =
          distance_to_go(config_.task, r.obs[size_t(k)][0], r.obs[size_t(k)][1]);
      infos[a] = mine;
    }
    return py::make_tuple(observations, rewards, terminations, truncations, infos);
  }

  py::array_t<float> state() const {
    if (!started_) throw std::logic_error("state() before reset(): call reset() first");
    return obs_array(env_->observe()[0]);
  }

  py::array_t<uint8_t> render() {
    if (!started_) throw std::logic_error("render() before reset(): call reset() first");
    if (!renderer_) renderer_ = std::make_unique<ui::OffscreenRenderer>(render_w_, render_h_);
    const TaskConfig& task = config_.task;
    const Env& env = *env_;
    const int w = render_w_, h = render_h_;
    const auto& rgba = renderer_->render([&] {
      namespace c = ui::colors;
      ImDrawList* dl = ImGui::GetBackgroundDrawList();
      dl->AddRectFilled(ImVec2(0, 0), ImVec2(float(w), float(h)), c::kBackground);
      const float caption = std::min(32.f, 0.06f * float(h));
      const auto tf =
          ui::fit_scene(task, ImVec2(6, caption + 4), ImVec2(float(w) - 6, float(h) - 6));
      ui::draw_room(dl, tf, task);
      if (env.done())
        ui::draw_episode(dl, tf, task, env.trajectory());
      else
        ui::draw_live(dl, tf, task, env.trajectory());
      std::string text = "step " + std::to_string(env.steps());
      if (env.done()) text += std::string(" - ") + outcome_name(last_outcome_);
      dl->AddText(ImVec2(8, 0.5f * (caption - ImGui::GetFontSize())), c::kText, text.c_str());
    });
    return rgb_array(rgba, w, h);
  }

  void close() { renderer_.reset(); }

  // The exact state for pickle and copy: the config, the episode's tape and
  // the start stream (the physics is deterministic, so the tape replays it).
  py::tuple getstate() const {
    const EnvTape& t = env_->tape();
    py::list actions;
    for (const auto& a : t.actions) actions.append(py::make_tuple(a[0], a[1]));
    const auto s = rng_.state();
    return py::make_tuple(to_toml(config_), name_of(starts_), render_w_, render_h_, started_,
                          seeded_, py::make_tuple(s[0], s[1], s[2], s[3]), pose_tuple(t.start),
                          actions, int(last_outcome_));
  }
  static std::unique_ptr<CoreEnv> setstate(const py::tuple& t) {
    if (t.size() != 10) throw InputError("not the state of a rodcarry env");
    const Config config = parse_config(t[0].cast<std::string>(), "a pickled env's config");
    auto env = std::make_unique<CoreEnv>(
        config, parse_or_throw<StartDistribution>(t[1].cast<std::string>(), "starts"),
        t[2].cast<int>(), t[3].cast<int>());
    env->started_ = t[4].cast<bool>();
    env->seeded_ = t[5].cast<bool>();
    env->rng_.set_state(t[6].cast<std::array<uint64_t, 4>>());
    if (env->started_) {
      EnvTape tape;
      tape.start = start_of(t[7].cast<std::array<double, 5>>());
      for (auto a : t[8].cast<py::list>()) {
        const auto pair = a.cast<std::array<int, 2>>();
        tape.actions.push_back({pair[0], pair[1]});
      }
      env->env_->restore(tape);
      env->last_outcome_ = Outcome(std::clamp(t[9].cast<int>(), 0, 3));
    }
    return env;
  }

 private:
  void add_potential(py::dict& info, const float* obs) const {
    info["potential"] = team_potential(config_.task, config_.train.shaping, obs);
  }
  static py::array_t<float> obs_array(const Obs& o) {
    py::array_t<float> a(kObsSize);
    std::copy(o.begin(), o.end(), a.mutable_data());
    return a;
  }

  Config config_;
  StartDistribution starts_;
  std::unique_ptr<Env> env_;
  Rng rng_;
  bool seeded_ = false, started_ = false;
  Outcome last_outcome_ = Outcome::Running;
  int render_w_, render_h_;
  std::unique_ptr<ui::OffscreenRenderer> renderer_;
};

// ---------------------------------------------------------------- the vector env

// Starts from `dist`, a share `door` of them with the rod centre within
// `depth` of the south wall (the learners' door-side starts, train.door_starts;
// no extra draw when the share is 0).
VecEnv::StartSampler sampler_for(const TaskConfig& task, StartDistribution dist, double door,
                                 double depth) {
  return [task, dist, door, depth](Rng& rng, int) {
    const bool near_door = door > 0 && rng.uniform() < door;
    return near_door ? draw_start(task, dist, rng, depth) : draw_start(task, dist, rng);
  };
}

// N envs in C++ (core/sim/vec_env.h), auto-resetting; numpy in and out.
class CoreVec {
 public:
  CoreVec(const Config& config, StartDistribution starts, int n, uint64_t seed, double door = 0,
          double depth = 3)
      : config_(config), starts_(starts), n_(n), door_(door), depth_(depth) {
    make(seed);
  }

  int size() const { return n_; }

  py::array_t<float> reset(uint64_t seed) {
    Busy busy(busy_);
    make(seed);
    return obs_copy(vec_->obs());
  }

  // `actions` is an N × 2 int32 array (checked in range here, before any env steps).
  py::tuple step(const py::array_t<int32_t, py::array::c_style>& actions) {
    const int32_t* a = actions.data();
    for (int e = 0; e < n_; ++e)
      for (int r = 0; r < 2; ++r) {
        const int v = a[e * 2 + r];
        if (v < 0 || v >= kActions)
          throw InputError("actions[" + std::to_string(e) + ", " + std::to_string(r) +
                           "] = " + std::to_string(v) + " is not an action: expected 0, 1, 2 or 3");
      }
    acts_.assign(a, a + size_t(n_) * 2);
    {
      // Another thread's call would run into this step while the GIL is
      // released: it is refused (busy_ is only read and set under the GIL).
      Busy busy(busy_);
      py::gil_scoped_release nogil;
      vec_->step(acts_);
    }
    py::array_t<float> rewards({n_, 2});
    py::array_t<bool> terminated(n_), truncated(n_), ended(n_), rod(n_);
    py::array_t<int8_t> outcome(n_), wall_robot(n_);
    py::array_t<int32_t> steps(n_);
    float* rw = rewards.mutable_data();
    bool *te = terminated.mutable_data(), *tr = truncated.mutable_data(),
         *en = ended.mutable_data(), *rc = rod.mutable_data();
    int8_t *oc = outcome.mutable_data(), *wr = wall_robot.mutable_data();
    int32_t* st = steps.mutable_data();
    for (int e = 0; e < n_; ++e) {
      rw[2 * e] = rw[2 * e + 1] = vec_->rewards()[size_t(e)];
      te[e] = vec_->terminated()[size_t(e)] != 0;
      tr[e] = vec_->truncated()[size_t(e)] != 0;
      en[e] = te[e] || tr[e];
      const StepInfo& info = vec_->infos()[size_t(e)];
      oc[e] = int8_t(info.outcome);
      wr[e] = int8_t(info.outcome == Outcome::Wall ? info.wall_robot + 1 : 0);
      rc[e] = info.rod_contact;
      st[e] = en[e] ? vec_->episode_steps(e) : vec_->env(e).steps();
    }
    py::dict infos;
    infos["final_observation"] = obs_copy(vec_->final_obs());
    infos["_final_observation"] = ended;
    infos["outcome"] = outcome;
    infos["episode_step"] = steps;
    infos["wall_robot"] = wall_robot;
    infos["rod_contact"] = rod;
    return py::make_tuple(obs_copy(vec_->obs()), rewards, terminated, truncated, infos);
  }

  py::array_t<float> obs() const {
    if (busy_) throw std::logic_error("VectorEnv: another thread is stepping this VectorEnv");
    return obs_copy(vec_->obs());
  }
  py::array_t<int32_t> episode_steps() {
    if (busy_) throw std::logic_error("VectorEnv: another thread is stepping this VectorEnv");
    py::array_t<int32_t> out(n_);
    for (int e = 0; e < n_; ++e) out.mutable_data()[e] = vec_->env(e).steps();
    return out;
  }

  py::tuple getstate() const {
    if (busy_)
      throw std::logic_error("a VectorEnv cannot be pickled while another thread steps it");
    const VecEnv::State s = vec_->state();
    py::list tapes, rngs;
    for (int e = 0; e < n_; ++e) {
      py::list actions;
      for (const auto& a : s.tapes[size_t(e)].actions) actions.append(py::make_tuple(a[0], a[1]));
      tapes.append(py::make_tuple(pose_tuple(s.tapes[size_t(e)].start), actions));
      const auto& r = s.rngs[size_t(e)];
      rngs.append(py::make_tuple(r[0], r[1], r[2], r[3]));
    }
    return py::make_tuple(to_toml(config_), name_of(starts_), n_, tapes, rngs, door_, depth_);
  }
  static std::unique_ptr<CoreVec> setstate(const py::tuple& t) {
    if (t.size() != 7) throw InputError("not the state of a rodcarry VectorEnv");
    const Config config = parse_config(t[0].cast<std::string>(), "a pickled VectorEnv's config");
    auto v = std::make_unique<CoreVec>(
        config, parse_or_throw<StartDistribution>(t[1].cast<std::string>(), "starts"),
        t[2].cast<int>(), 0, t[5].cast<double>(), t[6].cast<double>());
    VecEnv::State s;
    for (auto tape : t[3].cast<py::list>()) {
      const auto pair = tape.cast<py::tuple>();
      EnvTape et;
      et.start = start_of(pair[0].cast<std::array<double, 5>>());
      for (auto a : pair[1].cast<py::list>()) {
        const auto ab = a.cast<std::array<int, 2>>();
        et.actions.push_back({ab[0], ab[1]});
      }
      s.tapes.push_back(std::move(et));
    }
    for (auto r : t[4].cast<py::list>()) s.rngs.push_back(r.cast<std::array<uint64_t, 4>>());
    v->vec_->restore(s);
    return v;
  }

 private:
  void make(uint64_t seed) {
    vec_ = std::make_unique<VecEnv>(config_.task, n_, seed,
                                    sampler_for(config_.task, starts_, door_, depth_));
  }
  py::array_t<float> obs_copy(const std::vector<float>& src) const {
    py::array_t<float> a({n_, 2, kObsSize});
    std::copy(src.begin(), src.end(), a.mutable_data());
    return a;
  }

  struct Busy {
    explicit Busy(bool& flag) : flag_(flag) {
      if (flag_)
        throw std::logic_error(
            "VectorEnv: another thread is stepping this VectorEnv (one call at a time)");
      flag_ = true;
    }
    ~Busy() { flag_ = false; }
    bool& flag_;
  };

  Config config_;
  StartDistribution starts_;
  int n_;
  double door_, depth_;
  bool busy_ = false;
  std::unique_ptr<VecEnv> vec_;
  std::vector<int> acts_;
};

// ---------------------------------------------------------------- models

// LibTorch and OpenBLAS thread counts for the span of an evaluation: one each
// per evaluation thread, as `rodcarry eval` runs (the outcomes do not then
// depend on the core count), then what they were before, for the rest of
// the Python process.
class OneThreadEach {
 public:
  OneThreadEach() {
    torch_ = torch::get_num_threads();
    using Get = int (*)();
    using Set = void (*)(int);
    get_ = reinterpret_cast<Get>(dlsym(RTLD_DEFAULT, "openblas_get_num_threads"));
    set_ = reinterpret_cast<Set>(dlsym(RTLD_DEFAULT, "openblas_set_num_threads"));
    if (get_ && set_) {
      blas_ = get_();
      set_(1);
    }
    torch::set_num_threads(1);
  }
  ~OneThreadEach() {
    torch::set_num_threads(torch_);
    if (get_ && set_) set_(blas_);
  }

 private:
  int torch_ = 1, blas_ = 1;
  int (*get_)() = nullptr;
  void (*set_)(int) = nullptr;
};

class Model {
 public:
  Model(const std::vector<std::string>& paths, const Config& config) : paths_(paths) {
    if (paths.empty()) throw InputError("load_model: give a model or run directory");
    if (paths.size() > size_t(kMaxMembers))
      throw InputError("load_model: " + std::to_string(paths.size()) +
                       " models: an ensemble has at most " + std::to_string(kMaxMembers));
    std::vector<LoadedModel> loaded;
    for (const auto& p : paths) {
      loaded.push_back(load_model(p));
      dirs_.push_back(resolve_model_dir(p));
      fingerprints_.push_back(model_fingerprint(p));
    }
    policy_ = std::make_unique<ModelPolicy>(ensemble_of(std::move(loaded), paths), config.task);
  }

  const std::vector<std::string>& paths() const { return paths_; }
  const std::vector<std::string>& dirs() const { return dirs_; }
  const std::vector<std::string>& fingerprints() const { return fingerprints_; }
  const ModelMeta& meta() const { return policy_->meta(); }
  ModelPolicy& policy() { return *policy_; }
  std::mutex& mutex() { return mu_; }

  // n × controllers × actions Q values (paper scale) of n × 2 × 18 observations.
  py::array_t<float> q_values(const py::array_t<float, py::array::c_style>& obs, int n) {
    const int C = policy_->controllers(), A = meta().actions;
    std::vector<float> out;
    {
      py::gil_scoped_release nogil;
      std::lock_guard<std::mutex> lock(mu_);
      torch::NoGradGuard g;
      policy_->action_values(obs.data(), n, out);
    }
    py::array_t<float> a({n, C, A});
    std::copy(out.begin(), out.end(), a.mutable_data());
    return a;
  }

  // The greedy actions (n × 2, per robot; a joint action split) and max Q (n × 2).
  py::tuple act(const py::array_t<float, py::array::c_style>& obs, int n) {
    std::vector<Decision> dec(static_cast<size_t>(n));
    std::vector<Rng> rngs(static_cast<size_t>(n));
    {
      py::gil_scoped_release nogil;
      std::lock_guard<std::mutex> lock(mu_);
      policy_->act(obs.data(), n, rngs.data(), dec.data());
    }
    py::array_t<int64_t> actions({n, 2});
    py::array_t<float> max_q({n, 2});
    for (int e = 0; e < n; ++e)
      for (int r = 0; r < 2; ++r) {
        actions.mutable_data()[2 * e + r] = dec[size_t(e)].actions[size_t(r)];
        max_q.mutable_data()[2 * e + r] = dec[size_t(e)].max_q[size_t(r)];
      }
    return py::make_tuple(actions, max_q);
  }

 private:
  std::vector<std::string> paths_, dirs_, fingerprints_;
  std::unique_ptr<ModelPolicy> policy_;
  std::mutex mu_;
};

// A Python function as an evaluation policy: called with an n × 2 × 18
// float32 array, it returns n × 2 integer actions (robot 1, robot 2).
class PythonPolicy : public Policy {
 public:
  PythonPolicy(py::object fn, std::string label) : fn_(std::move(fn)), label_(std::move(label)) {}
  ~PythonPolicy() override {
    py::gil_scoped_acquire gil;
    fn_ = py::object();
  }
  std::string name() const override { return label_; }
  int controllers() const override { return 2; }
  bool has_q() const override { return false; }
  void act(const float* obs, int n, Rng*, Decision* out) override {
    py::gil_scoped_acquire gil;
    py::array_t<float> in({n, 2, kObsSize});
    std::copy(obs, obs + size_t(n) * 2 * kObsSize, in.mutable_data());
    py::object res = fn_(in);
    py::array arr = py::array::ensure(res);
    const std::string expected = "expected an array of " + std::to_string(n) +
                                 " x 2 integer actions in [0, 3] (robot 1, robot 2 per row)";
    if (!arr || (arr.dtype().kind() != 'i' && arr.dtype().kind() != 'u'))
      throw InputError("the policy " + label_ + " returned " +
                       py::repr(res).cast<std::string>().substr(0, 80) + ": " + expected);
    if (arr.ndim() != 2 || arr.shape(0) != n || arr.shape(1) != 2) {
      std::string shape;
      for (py::ssize_t d = 0; d < arr.ndim(); ++d)
        shape += (d ? " x " : "") + std::to_string(arr.shape(d));
      throw InputError("the policy " + label_ + " returned an array of shape (" + shape +
                       "): " + expected);
    }
    auto a = py::array_t<int64_t, py::array::c_style | py::array::forcecast>::ensure(arr);
    for (int e = 0; e < n; ++e)
      for (int r = 0; r < 2; ++r) {
        const int64_t v = a.data()[2 * e + r];
        if (v < 0 || v >= kActions)
          throw InputError("the policy " + label_ + " returned action " + std::to_string(v) +
                           " (row " + std::to_string(e) + ", robot " + std::to_string(r + 1) +
                           "): " + expected);
        out[e].actions[size_t(r)] = int(v);
      }
  }
  std::unique_ptr<Policy> clone() const override {
    py::gil_scoped_acquire gil;
    return std::make_unique<PythonPolicy>(fn_, label_);
  }

 private:
  py::object fn_;
  std::string label_;
};

// Runs evaluate() off the GIL, checking for Ctrl-C (KeyboardInterrupt) five
// times a second: it stops the trials and raises.
EvalResult evaluate_interruptible(const TaskConfig& task, const Policy& policy, EvalOptions opt) {
  std::atomic<bool> stop{false};
  opt.stop = &stop;
  std::mutex mu;
  std::condition_variable cv;
  bool finished = false, interrupted = false;
  std::exception_ptr error;
  EvalResult result;
  {
    py::gil_scoped_release nogil;
    std::thread worker([&] {
      try {
        result = evaluate(task, policy, opt);
      } catch (...) {
        error = std::current_exception();
      }
      std::lock_guard<std::mutex> lock(mu);
      finished = true;
      cv.notify_all();
    });
    for (;;) {
      {
        std::unique_lock<std::mutex> lock(mu);
        if (cv.wait_for(lock, std::chrono::milliseconds(200), [&] { return finished; })) break;
      }
      py::gil_scoped_acquire gil;
      if (PyErr_CheckSignals() != 0) {
        interrupted = true;
        stop = true;
        break;
      }
    }
    worker.join();
  }
  if (interrupted) throw py::error_already_set();
  if (error) std::rethrow_exception(error);
  return result;
}

}  // namespace

namespace {

std::vector<InitialCondition> starts_of(const std::vector<std::array<double, 5>>& poses) {
  std::vector<InitialCondition> out;
  for (const auto& p : poses) out.push_back(start_of(p));
  return out;
}

// `rodcarry eval --json`'s object for a policy: a Model, "random" or a Python
// function. `given` and `names` are the presets' (or the pose's) starts,
// `given_kind` "presets" or "pose" (empty: random starts).
std::string evaluate_policy(py::object policy, int trials, uint64_t seed, const std::string& starts,
                            double state_noise, double action_random,
                            const std::vector<std::array<double, 5>>& given,
                            const std::vector<std::string>& names, const std::string& given_kind,
                            const std::string& config_path, const std::vector<std::string>& sets,
                            int threads, int batch, const std::string& failures) {
  const Config config = make_config(config_path, sets);
  if (!failures.empty()) check_output_file("failures", failures, ".toml");
  EvalOptions opt;
  opt.trials = trials;
  opt.seed = seed;
  opt.distribution = parse_or_throw<StartDistribution>(starts, "starts");
  opt.state_noise = state_noise;
  opt.action_random = action_random;
  opt.starts = starts_of(given);
  for (const auto& ic : opt.starts)
    if (auto problem = check_start(config.task, ic))
      throw InputError("start (" + std::to_string(ic.x) + ", " + std::to_string(ic.y) + ", " +
                       std::to_string(ic.phi) + "): " + problem->message);
  opt.threads = threads;
  opt.batch = batch;

  EvalSetup setup;
  setup.names = names;
  setup.random_starts = given_kind.empty();
  setup.starts = given_kind.empty() ? name_of(opt.distribution) : given_kind;
  setup.state_noise = state_noise;
  setup.action_random = action_random;

  EvalResult r;
  std::unique_ptr<Policy> owned;
  if (py::isinstance<Model>(policy)) {
    Model& m = policy.cast<Model&>();
    {
      std::lock_guard<std::mutex> lock(m.mutex());
      owned = std::make_unique<ModelPolicy>(copy_model(m.policy().model()), config.task);
    }
    setup.models = m.dirs();
    setup.members = m.meta().members;
    OneThreadEach pinned;
    r = evaluate_interruptible(config.task, *owned, opt);
  } else if (py::isinstance<py::str>(policy)) {
    if (policy.cast<std::string>() != "random")
      throw InputError("policy " + policy.cast<std::string>() + ": expected random");
    setup.random_policy = true;
    owned = std::make_unique<RandomPolicy>();
    r = evaluate_interruptible(config.task, *owned, opt);
  } else {
    std::string label = "python function";
    if (py::hasattr(policy, "__qualname__"))
      label += " " + policy.attr("__qualname__").cast<std::string>();
    setup.policy = label;
    // The function runs under the GIL: one evaluation thread (the trials are
    // the same whatever the thread count).
    opt.threads = 1;
    PythonPolicy p(policy, label);
    r = evaluate(config.task, p, opt);
  }
  if (r.stopped) throw std::runtime_error("the evaluation was stopped before its trials ended");
  if (!failures.empty()) {
    const std::vector<Preset> failed = failed_trials(
        r, names,
        std::string(name_of(opt.distribution)) + " starts, seed " + std::to_string(seed) + ",");
    setup.failures_written = save_presets(failures, failed);
    setup.has_failures = true;
    setup.failures_file = failures;
    setup.failures_count = size_t(r.wall) + size_t(r.timeout);
  }
  return eval_report_json(r, setup);
}

py::dict progress_columns(const std::string& path) {
  const std::vector<EpisodeRow> rows = read_progress(path);
  const py::ssize_t n = py::ssize_t(rows.size());
  py::array_t<int64_t> episode(n), step(n), success(n);
  py::array_t<double> ret(n), avg(n), eps(n), loss(n), mq(n), dq(n), wall(n);
  for (py::ssize_t i = 0; i < n; ++i) {
    const EpisodeRow& r = rows[size_t(i)];
    episode.mutable_data()[i] = r.episode;
    step.mutable_data()[i] = r.step;
    success.mutable_data()[i] = r.success;
    ret.mutable_data()[i] = r.ret;
    avg.mutable_data()[i] = r.avg_return;
    eps.mutable_data()[i] = r.epsilon;
    loss.mutable_data()[i] = r.loss;
    mq.mutable_data()[i] = r.mean_max_q;
    dq.mutable_data()[i] = r.delta_q;
    wall.mutable_data()[i] = r.wall_time;
  }
  py::dict d;
  d["episode"] = episode;
  d["step"] = step;
  d["return"] = ret;
  d["avg_return"] = avg;
  d["success"] = success;
  d["epsilon"] = eps;
  d["loss"] = loss;
  d["mean_max_q"] = mq;
  d["delta_q"] = dq;
  d["wall_time"] = wall;
  return d;
}

py::dict meta_dict(const ModelMeta& m) {
  py::dict d;
  d["algorithm"] = name_of(m.algorithm);
  d["obs_size"] = m.obs_size;
  d["actions"] = m.actions;
  d["hidden"] = m.hidden;
  d["input"] = name_of(m.input);
  d["head"] = name_of(m.head);
  d["interactions"] = m.interactions;
  d["episodes"] = m.episodes;
  d["shaping"] = m.shaping;
  d["reward_scale"] = m.reward_scale;
  d["members"] = m.members;
  d["trainings"] = m.trainings;
  d["version"] = m.version;
  return d;
}

}  // namespace

PYBIND11_MODULE(_rodcarry, m) {
  m.doc() = "rodcarry's C++ core (the Python package rodcarry wraps it; docs/python.md)";
  static py::exception<InputError> input_error(m, "InputError", PyExc_ValueError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const InputError& e) {
      input_error(e.what());
    } catch (const IoError& e) {
      PyErr_SetString(PyExc_OSError, e.what());
    }
  });

  m.attr("OBS_SIZE") = kObsSize;
  m.attr("ACTIONS") = kActions;
  m.attr("JOINT_ACTIONS") = kJointActions;
  m.attr("MODEL_VERSION") = kModelVersion;

  m.def("config_toml", [](const std::string& path, const std::vector<std::string>& sets) {
    return to_toml(make_config(path, sets));
  });
  m.def("config_keys", &config_keys);
  m.def("horizon", [](const std::string& path, const std::vector<std::string>& sets) {
    return make_config(path, sets).task.horizon;
  });
  m.def("asset_path", &asset_path);
  m.def("shipped_model", [](const std::string& algo) {
    return shipped_model(parse_or_throw<Algo>(algo, "algorithm"));
  });
  m.def("parse_pose", [](const std::string& text) { return pose_tuple(parse_pose(text)); });
  m.def("check_start",
        [](const std::array<double, 5>& pose, const std::string& path,
           const std::vector<std::string>& sets) -> py::object {
          if (auto problem = check_start(make_config(path, sets).task, start_of(pose)))
            return py::make_tuple(problem->part, problem->message);
          return py::none();
        });
  m.def("load_presets",
        [](const std::string& file, const std::string& path, const std::vector<std::string>& sets) {
          py::list out;
          for (const auto& p : load_presets(file, make_config(path, sets).task))
            out.append(py::make_tuple(p.name, pose_tuple(p.start)));
          return out;
        });
  m.def("perpendicular_start",
        [](double x, double y, double phi) { return pose_tuple(perpendicular_start(x, y, phi)); });
  m.def("read_progress", &progress_columns);
  m.def("team_potential", [](const py::array_t<float, py::array::c_style>& obs, int n, double scale,
                             const std::string& path, const std::vector<std::string>& sets) {
    const TaskConfig task = make_config(path, sets).task;
    py::array_t<double> out(n);
    for (int e = 0; e < n; ++e)
      out.mutable_data()[e] = team_potential(task, scale, obs.data() + size_t(e) * 2 * kObsSize);
    return out;
  });
  m.def("write_png",
        [](const std::string& path, const py::array_t<uint8_t, py::array::c_style>& rgb) {
          if (rgb.ndim() != 3 || rgb.shape(2) != 3 || rgb.shape(0) < 1 || rgb.shape(1) < 1)
            throw InputError("save_png: expected an H x W x 3 uint8 image");
          check_output_file("save_png", path, ".png");
          const int h = int(rgb.shape(0)), w = int(rgb.shape(1));
          std::vector<uint8_t> rgba(size_t(w) * size_t(h) * 4);
          for (size_t i = 0, n = size_t(w) * size_t(h); i < n; ++i) {
            rgba[4 * i] = rgb.data()[3 * i];
            rgba[4 * i + 1] = rgb.data()[3 * i + 1];
            rgba[4 * i + 2] = rgb.data()[3 * i + 2];
            rgba[4 * i + 3] = 255;
          }
          ui::write_png(path, w, h, rgba);
        });
  m.def("evaluate", &evaluate_policy);

  py::class_<CoreEnv>(m, "CoreEnv")
      .def(py::init([](const std::string& path, const std::vector<std::string>& sets,
                       const std::string& starts, int w, int h) {
        return std::make_unique<CoreEnv>(make_config(path, sets),
                                         parse_or_throw<StartDistribution>(starts, "starts"), w, h);
      }))
      .def("reset_drawn",
           [](CoreEnv& e, std::optional<uint64_t> seed) { return e.reset(e.draw(seed)); })
      .def("reset_at",
           [](CoreEnv& e, const std::array<double, 5>& pose, std::optional<uint64_t> seed) {
             const InitialCondition ic = start_of(pose);
             if (auto problem = check_start(e.config().task, ic))
               throw InputError("start (" + std::to_string(ic.x) + ", " + std::to_string(ic.y) +
                                ", " + std::to_string(ic.phi) + ", " + std::to_string(ic.theta1) +
                                ", " + std::to_string(ic.theta2) + "): " + problem->message);
             if (seed) e.reseed_only(*seed);
             return e.reset(ic);
           })
      .def("step", &CoreEnv::step)
      .def("load_presets",
           [](const CoreEnv& e, const std::string& file) {
             py::list out;
             for (const auto& p : load_presets(file, e.config().task))
               out.append(py::make_tuple(p.name, pose_tuple(p.start)));
             return out;
           })
      .def("state", &CoreEnv::state)
      .def("render", &CoreEnv::render)
      .def("close", &CoreEnv::close)
      .def_property_readonly("steps", &CoreEnv::steps)
      .def_property_readonly("done", &CoreEnv::done)
      .def_property_readonly("started", &CoreEnv::started)
      .def_property_readonly("horizon", [](const CoreEnv& e) { return e.config().task.horizon; })
      .def_property_readonly("config_toml", [](const CoreEnv& e) { return to_toml(e.config()); })
      .def_property_readonly("start", [](const CoreEnv& e) { return pose_tuple(e.env().start()); })
      .def_property_readonly(
          "trajectory",
          [](const CoreEnv& e) {
            const auto& f = e.env().trajectory();
            py::array_t<double> a({py::ssize_t(f.size()), py::ssize_t(3), py::ssize_t(3)});
            double* p = a.mutable_data();
            for (const Frame& fr : f) {
              for (const Pose2* q : {&fr.robots[0], &fr.robots[1], &fr.rod}) {
                *p++ = q->x;
                *p++ = q->y;
                *p++ = q->theta;
              }
            }
            return a;
          })
      .def(py::pickle([](const CoreEnv& e) { return e.getstate(); },
                      [](const py::tuple& t) { return CoreEnv::setstate(t); }));

  py::class_<CoreVec>(m, "CoreVec")
      .def(py::init([](int n, const std::string& path, const std::vector<std::string>& sets,
                       const std::string& starts, uint64_t seed, double door, double depth) {
        return std::make_unique<CoreVec>(make_config(path, sets),
                                         parse_or_throw<StartDistribution>(starts, "starts"), n,
                                         seed, door, depth);
      }))
      .def("reset", &CoreVec::reset)
      .def("step", &CoreVec::step)
      .def("obs", &CoreVec::obs)
      .def("episode_steps", &CoreVec::episode_steps)
      .def_property_readonly("size", &CoreVec::size)
      .def(py::pickle([](const CoreVec& v) { return v.getstate(); },
                      [](const py::tuple& t) { return CoreVec::setstate(t); }));

  py::class_<Model>(m, "CoreModel")
      .def(py::init([](const std::vector<std::string>& paths, const std::string& path,
                       const std::vector<std::string>& sets) {
        return std::make_unique<Model>(paths, make_config(path, sets));
      }))
      .def("q_values", &Model::q_values)
      .def("act", &Model::act)
      .def_property_readonly("meta", [](const Model& md) { return meta_dict(md.meta()); })
      .def_property_readonly("paths", &Model::paths)
      .def_property_readonly("dirs", &Model::dirs)
      .def_property_readonly("fingerprints", &Model::fingerprints)
      .def_property_readonly("controllers",
                             [](const Model& md) { return controllers(md.meta().algorithm); });
}
