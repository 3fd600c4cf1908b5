#include "core/learn/session.h"

#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <map>
#include <thread>

#include "core/learn/model_file.h"
#include "core/learn/model_policy.h"
#include "core/learn/run.h"
#include "core/learn/value_map.h"
#include "core/sim/error.h"
#include "core/sim/files.h"
#include "core/sim/run_dir.h"
#include "core/sim/starts.h"
#include "core/sim/stats.h"

namespace rodcarry {

namespace {
double now_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}
}  // namespace

// Everything the worker thread owns. Only the thread touches it after start(),
// apart from the two locks and the quit flag.
struct Session::Worker {
  Worker(Session& owner, const Config& config, SessionOptions options)
      : session(owner), config(config), options(std::move(options)) {
    watch_seed = this->options.seed * 1000003ULL;
    published = std::make_shared<Snapshot>(state);
  }

  Session& session;
  Config config;
  SessionOptions options;
  std::thread thread;
  std::atomic<bool> quit{false};

  mutable std::mutex snapshot_mutex;
  std::shared_ptr<const Snapshot> published;

  Snapshot state;
  std::unique_ptr<Run> run;
  std::unique_ptr<ModelPolicy> policy;
  std::unique_ptr<Env> watch;
  bool single_episode = false;
  uint64_t watch_seed = 0, next_record_id = 1;
  int display_env = 0;
  double speed_before_run = 2;  // the watching speed a run's stop goes back to
  double last_publish = -1, next_tick = 0, rate_t0 = 0;
  int64_t rate_i0 = 0;
  bool dirty = true;

  void load_model(const std::string& path);
  void loop();
  void take_commands();
  void apply(const PendingCommands& c);
  void fail(SessionError::Kind kind, const std::string& message);
  void start_training(Algo algo);
  void stop_training(bool finished);
  void end_run_quietly();
  void train_step();
  void watch_step();
  void begin_watch(const InitialCondition& start, bool single);
  void watch_new_episode();
  // `watched`: an episode of the policy watched (not of training): a failed
  // one is kept among the failures.
  void finish_live(Outcome outcome, const std::string& source, int64_t training_episode,
                   bool watched = false);
  // The last `last` rows the run wrote, onto the training plots.
  void push_history(size_t last);
  // After run->finish(): the rows and counters of where the members met.
  void take_final_rows();
  void publish_validation();  // the run's validation and time to policy into state
  void publish(bool force);
  void pace();
  // The policy the probes, value maps and version curves use: the loaded
  // model, or a copy of the training run's networks (refreshed every second).
  ModelPolicy* shown_policy();
  void bump_model() { ++state.model_version; }
  Env* live_env();
  void apply_push(const PendingCommands& c);
  void do_probe(const InitialCondition& ic);
  void do_value_map(const ValueMapRequest& r);
  void use_run_policy();
  void do_branch(const BranchRequest& b);
  void do_open_versions(const std::string& run);
  void do_version_curves(const VersionRequest& r);
  const EpisodeRecord* find_record(uint64_t id) const;

  std::unique_ptr<ModelPolicy> training_copy;
  double training_copy_at = -1;
  std::map<std::string, std::unique_ptr<ModelPolicy>> version_models;
  std::optional<ValueMapRequest> last_map;
  uint64_t last_map_model = 0;
  double last_map_at = -1;
  std::string start_name = "the placed start";  // what a single episode's start is called
  int wheel_last = -1;  // the action last driven by hand in this episode (-1: none yet)
};

Session::Session(const Config& config, SessionOptions options)
    : worker_(std::make_unique<Worker>(*this, config, std::move(options))) {}

Session::~Session() { stop(); }

void Session::load_model(const std::string& path) { worker_->load_model(path); }

bool Session::running() const { return worker_->thread.joinable(); }

void Session::start() {
  Worker& w = *worker_;
  if (w.thread.joinable()) return;
  w.quit = false;
  if (w.policy) w.watch_new_episode();
  w.publish(true);
  w.thread = std::thread([&w] { w.loop(); });
}

void Session::stop() {
  Worker& w = *worker_;
  if (!w.thread.joinable()) return;
  w.quit = true;
  w.thread.join();
}

std::shared_ptr<const Snapshot> Session::snapshot() const {
  std::lock_guard<std::mutex> lock(worker_->snapshot_mutex);
  return worker_->published;
}

void Session::Worker::load_model(const std::string& path) {
  LoadedModel m = rodcarry::load_model(path);
  state.algo = m.meta.algorithm;
  const int members = m.meta.members;
  policy = std::make_unique<ModelPolicy>(std::move(m), config.task);
  state.has_policy = true;
  state.model_source = path;
  state.model_is_run = false;
  state.status = "loaded " + path + " (" + name_of(*state.algo) +
                 (members > 1 ? ", an ensemble of " + std::to_string(members) : std::string()) +
                 ")";
  bump_model();
}

void Session::Worker::loop() {
  if (options.learner_nice > 0) {
    // This thread only (Linux's nice is per thread); the members' threads,
    // started from here, inherit it. Raising it cannot fail for lack of
    // rights; if it fails anyway the session runs at the process's.
    const auto tid = id_t(syscall(SYS_gettid));
    errno = 0;
    const int now = getpriority(PRIO_PROCESS, tid);
    if (errno == 0) (void)setpriority(PRIO_PROCESS, tid, std::min(19, now + options.learner_nice));
  }
  rate_t0 = now_s();
  next_tick = now_s();
  while (!quit) {
    take_commands();
    // The run's clock counts training only: not a pause, nor an episode of
    // its policy from a placed start (wall_time, the time to policy).
    if (run) run->hold_clock(state.activity != Activity::Training);
    switch (state.activity) {
      case Activity::Training:
        try {
          train_step();
        } catch (const TrainingDiverged& e) {
          end_run_quietly();  // the last checkpoint stands; final/ is not written from bad weights
          fail(SessionError::Kind::Training, std::string("training stopped: ") + e.what());
        } catch (const IoError& e) {
          end_run_quietly();  // the last good checkpoint stands
          fail(SessionError::Kind::Io, std::string("training stopped: ") + e.what());
        }
        break;
      case Activity::Watching:
        if (state.watch_gate && state.watch_steps >= state.watch_gate) {
          // A recording has not taken the last step yet: wait for it.
          std::this_thread::sleep_for(std::chrono::milliseconds(1));
          next_tick = now_s();
          publish(false);
          continue;
        }
        watch_step();
        break;
      case Activity::Idle:
      case Activity::Paused:
        std::this_thread::sleep_for(std::chrono::milliseconds(4));
        break;
    }
    publish(false);
    if (state.activity == Activity::Training || state.activity == Activity::Watching) pace();
  }
  if (run) {
    try {
      run->finish(true);
      take_final_rows();
      state.status = "stopped; checkpoint saved in " + state.run_dir;
    } catch (const std::exception& e) {
      fail(SessionError::Kind::Io, std::string("the run could not be saved: ") + e.what());
    }
    run.reset();
  }
  publish(true);
}

void Session::Worker::pace() {
  if (state.speed <= 0) return;  // as fast as possible
  const double period = config.task.control_period / state.speed;
  next_tick += period;
  const double now = now_s();
  if (next_tick < now - 0.25) next_tick = now;  // fell behind: do not race to catch up
  // Sleep in short slices so a quit is seen at once.
  while (!quit && now_s() < next_tick)
    std::this_thread::sleep_for(std::chrono::duration<double>(std::min(0.01, next_tick - now_s())));
}

void Session::Worker::take_commands() {
  PendingCommands c;
  {
    std::unique_lock<std::mutex> lock(session.commands_mutex_, std::try_to_lock);
    if (!lock.owns_lock()) return;  // the UI is writing: take them next time
    c = session.pending_;
    session.pending_ = PendingCommands{};
  }
  if (c.any()) apply(c);
}

void Session::Worker::fail(SessionError::Kind kind, const std::string& message) {
  state.error = {kind, message};
  state.status = message;
  dirty = true;
}

void Session::Worker::end_run_quietly() {
  run.reset();
  state.has_trainer = false;
  state.stopping = false;
  state.speed = speed_before_run;  // however the run ended, the watching speed of before it
  state.activity = policy ? Activity::Paused : Activity::Idle;
  state.epsilon.reset();
  state.loss.reset();
  state.steps_per_s.reset();
}

void Session::Worker::watch_new_episode() {
  // The watched episodes start anywhere a user could place the robots.
  Rng rng(watch_seed++, 0);
  begin_watch(draw_start(config.task, StartDistribution::Any, rng), false);
}

void Session::Worker::apply(const PendingCommands& c) {
  state.error = {};
  try {
    // The wheel first.
    if (c.wheel_hold) state.wheel_hold = *c.wheel_hold;
    if (c.wheel_input) state.wheel_input = *c.wheel_input;
    if (c.wheel && std::clamp(*c.wheel, -1, 1) != state.wheel) {
      state.wheel = std::clamp(*c.wheel, -1, 1);
      state.wheel_input = {};
      wheel_last = -1;
      state.status = state.wheel < 0 ? std::string("the policy drives both robots again")
                                     : "robot " + std::to_string(state.wheel + 1) +
                                           " is yours: the arrow keys or W/A/S/D drive it, the "
                                           "policy drives the other";
    }
    if (c.watch_gate) state.watch_gate = *c.watch_gate;
    if (c.speed) {
      state.speed = std::max(0.0, *c.speed);
      next_tick = now_s();
      dirty = true;
    }
    if (c.stop && run) stop_training(false);
    if (c.reset) {
      if (run) stop_training(false);
      state.history.clear();
      state.recorded.clear();
      state.failures.clear();
      state.interactions = state.episodes = 0;
      if (policy)
        watch_new_episode();
      else
        state.activity = Activity::Idle;
      state.status = "reset: the plots and the replay list are cleared";
    }
    if (c.load_model) {
      if (run) throw InputError("stop the training run before loading a model");
      load_model(*c.load_model);
      watch_new_episode();
    }
    if (c.start_training) {
      if (run) throw InputError("a training run is already going; stop it first");
      start_training(*c.start_training);
    }
    if (c.save_model) {
      if (run) {
        run->save_model_to(*c.save_model);
      } else if (policy) {
        save_model(*c.save_model, policy->model().meta, policy->model().nets);
      } else {
        throw InputError("there is no model to save");
      }
      state.status = "saved the model in " + *c.save_model;
    }
    if (c.new_episode && !run) {
      if (!policy) throw InputError("load a model or start training first: no policy to run");
      watch_new_episode();
      state.status = "a new episode from a random start (any headings)";
    }
    if (c.run_from) {
      if (!policy && !run)
        throw InputError("load a model or start training first: no policy to run");
      if (run) use_run_policy();
      begin_watch(*c.run_from, true);  // throws InputError for an invalid start
      if (!c.run_from_name.empty()) start_name = c.run_from_name;
      state.status = std::string("running the ") + name_of(*state.algo) + " policy greedily from " +
                     start_name;
      if (state.wheel >= 0) {
        // A driver starts when ready: at the start, paused.
        state.activity = Activity::Paused;
        state.status = start_name + " placed with robot " + std::to_string(state.wheel + 1) +
                       " yours, paused: a direction key drives one step, Space runs on";
      }
    }
    if (c.push || c.release) apply_push(c);
    if (c.probe) do_probe(*c.probe);
    if (c.value_map) do_value_map(*c.value_map);
    if (c.branch) do_branch(*c.branch);
    if (c.open_versions) do_open_versions(*c.open_versions);
    if (c.version_curves) do_version_curves(*c.version_curves);
    if (c.pause && (state.activity == Activity::Training || state.activity == Activity::Watching)) {
      state.activity = Activity::Paused;
      state.steps_per_s.reset();
      state.status = "paused: Resume (Space) goes on, Step (→) advances one step";
    }
    if (c.resume && state.activity != Activity::Training) {
      if (run) {
        state.activity = Activity::Training;
        display_env = run->trainer().env().size() - 1;
        state.live = EpisodeRecord{};
        state.status = "training";
        rate_t0 = now_s();
        rate_i0 = run->trainer().interactions();
      } else if (policy) {
        if (!watch || watch->done()) watch_new_episode();
        state.activity = Activity::Watching;
        state.status = "watching the greedy policy";
      }
      next_tick = now_s();
    }
    if (c.single_step && state.activity == Activity::Paused) {
      if (run && (!watch || watch->done() || !single_episode)) {
        // A finished watched episode (a branch, a placed run) still on
        // screen: training's step starts its own record, as Resume does.
        if (state.live.outcome != Outcome::Running) {
          state.live = EpisodeRecord{};
          display_env = run->trainer().env().size() - 1;
        }
        // The Step is training: its seconds (and a validation it brings) count.
        run->hold_clock(false);
        train_step();
        if (run) run->hold_clock(true);
      } else if (watch && !watch->done()) {
        // A Step a person drove (a press of a direction while paused): those directions for
        // this one step, whatever is held by the time it is taken.
        const WheelInput held = state.wheel_input;
        if (c.wheel_step) state.wheel_input = *c.wheel_step;
        watch_step();
        state.wheel_input = held;
      }
      if (state.activity != Activity::Idle) state.activity = Activity::Paused;
    }
  } catch (const IoError& e) {
    fail(SessionError::Kind::Io, e.what());
  } catch (const std::exception& e) {
    fail(SessionError::Kind::Input, e.what());
  }
  dirty = true;
}

void Session::Worker::start_training(Algo algo) {
  Config cfg = config;
  cfg.train.algo = algo;
  validate(cfg);
  RunSetup setup;
  setup.dir = options.run_dir.empty()
                  ? default_run_dir(options.runs_root, "gui__", algo, options.seed)
                  : options.run_dir;
  setup.stop = &quit;
  setup.say = [this](const std::string& text) {
    state.status = text;
    dirty = true;
  };
  run = Run::create(cfg, options.seed, setup);
  options.run_dir.clear();  // a second run gets its own directory
  state.run_dir = run->dir();
  state.algo = algo;
  state.has_trainer = true;
  state.activity = Activity::Training;
  speed_before_run = state.speed;
  state.speed = 0;  // a new run trains as fast as it can; the speed control slows it
  state.history.clear();
  state.interactions = state.episodes = 0;
  state.members = run->members();
  display_env = run->trainer().env().size() - 1;  // the demonstrating envs come first
  state.live = EpisodeRecord{};
  rate_t0 = now_s();
  rate_i0 = 0;
  state.status = std::string("training ") + name_of(algo) +
                 (run->members() > 1 ? " (" + std::to_string(run->members()) +
                                           " members; the scene shows member 1)"
                                     : "") +
                 " in " + run->dir();
  bump_model();
}

void Session::Worker::push_history(size_t last) {
  const auto& rows = run->recent();
  for (size_t i = rows.size() - std::min(last, rows.size()); i < rows.size(); ++i) {
    const EpisodeRow& r = rows[i];
    state.history.push({r.step, float(r.avg_return), run->recent_success100()[i], float(r.loss),
                        float(r.epsilon), float(r.delta_q), float(r.wall_time)});
  }
}

void Session::Worker::take_final_rows() {
  // The members meet at the end: the rows of their steps past member 0's.
  push_history(size_t(std::max<int64_t>(0, run->total_episodes() - state.episodes)));
  state.interactions = run->trainer().interactions();
  state.episodes = run->total_episodes();
  publish_validation();
}

void Session::Worker::publish_validation() {
  state.select_every = run->config().train.select_every;
  state.validation = run->last_validation();
  state.validated_at = run->last_validated();
  if (state.time_to_policy.size() != run->time_to_policy().size())
    state.time_to_policy = run->time_to_policy();
}

void Session::Worker::stop_training(bool finished) {
  // Writing a checkpoint and final/ takes seconds: say so first.
  state.status = std::string(finished ? "training finished: writing final/"
                                      : "stopping: writing the checkpoint and final/") +
                 (run->members() > 1 ? " of every member" : "") + "…";
  state.stopping = true;
  publish(true);
  try {
    // At its end the loop's pass finishes the run (final/, the last
    // validation); a Stop ends it early (a checkpoint, final/).
    if (finished)
      run->advance();
    else
      run->finish(true);
  } catch (...) {
    state.stopping = false;  // the run stands (its last checkpoint): Stop may be tried again
    throw;
  }
  take_final_rows();
  // The trained networks become the greedy policy on screen.
  policy = std::make_unique<ModelPolicy>(run->model_copy(), config.task);
  state.has_policy = true;
  state.model_source = state.run_dir + "/final";
  state.model_is_run = true;
  bump_model();
  end_run_quietly();
  // The news first: a status box too narrow for the path still says it.
  state.status = std::string(finished ? "training finished" : "training stopped") +
                 ": the scene runs the model just trained, saved in " + state.run_dir + "/final";
  watch_new_episode();
}

void Session::Worker::train_step() {
  Trainer& t = run->trainer();
  const int d = display_env;
  if (state.live.frames.empty()) state.live.frames.push_back(frame_of(t.env().env(d).state()));
  const bool demo = t.demonstration(d);
  const bool pushed = t.env().env(d).push().has_value();  // a hand acts during this step
  if (!run->advance()) {  // the app quits (the stop flag): the loop's pass has finished the run
    take_final_rows();
    state.status = "stopped; checkpoint saved in " + state.run_dir;
    run.reset();
    return;
  }  // (throws TrainingDiverged / IoError: handled in loop())
  const auto& rows = run->recent();
  push_history(rows.size());
  // The displayed env: its Q-values at the observation it acted on.
  EpisodeRecord& live = state.live;
  live.controllers = t.controllers();
  live.actions = t.actions();
  live.has_q = true;
  const std::vector<float> q = t.paper_q(d);
  const std::vector<int> a = t.chosen(d);
  live.action_q.insert(live.action_q.end(), q.begin(), q.end());
  live.observations.insert(live.observations.end(), t.acted_obs(d), t.acted_obs(d) + 2 * kObsSize);
  live.perturbed.push_back(uint8_t(pushed));
  const LearnerLayout layout(t.config().train.algo);
  live.max_q.push_back(layout.greedy(q.data()).max_q);
  state.running_dq = delta_q(live.max_q);
  state.last_actions = layout.robot_actions(a.data());
  const VecEnv& v = t.env();
  const bool ended = v.terminated()[size_t(d)] || v.truncated()[size_t(d)];
  if (ended) {
    live.frames.push_back(v.ended_frame(d));
    live.tape = v.ended_tape(d);
    const Outcome o = v.infos()[size_t(d)].outcome;
    const int64_t number = t.ended_episode(d);
    char source[96];
    std::snprintf(source, sizeof source, "%straining episode %lld, ε = %.3f",
                  run->members() > 1 ? "member 1's " : "", (long long)number, t.epsilon());
    finish_live(o == Outcome::Running ? Outcome::Timeout : o,
                demo ? "scripted demonstration" : source, demo ? 0 : number);
    state.live.frames.push_back(frame_of(t.env().env(d).state()));
  } else {
    live.frames.push_back(frame_of(t.env().env(d).state()));
  }
  state.interactions = t.interactions();
  state.episodes = run->total_episodes();
  publish_validation();
  state.epsilon = t.epsilon();
  if (!rows.empty()) state.loss = rows.back().loss;
  const double now = now_s();
  if (now - training_copy_at > 1.0)
    bump_model();  // the networks moved on: maps and probes may be redone
  // A rate only while training runs: a Step while paused is no rate (it
  // read "22 env steps/s", one step over the seconds since the pause).
  if (state.activity == Activity::Training && now - rate_t0 > 0.5) {
    state.steps_per_s = double(t.interactions() - rate_i0) / (now - rate_t0);
    rate_t0 = now;
    rate_i0 = t.interactions();
  }
  if (run->done()) stop_training(true);
  dirty = true;
}

ModelPolicy* Session::Worker::shown_policy() {
  if (run) {
    const double now = now_s();
    if (!training_copy || now - training_copy_at > 1.0) {
      training_copy = std::make_unique<ModelPolicy>(run->model_copy(), config.task);
      training_copy_at = now;
    }
    return training_copy.get();
  }
  return policy.get();
}

Env* Session::Worker::live_env() {
  if (state.activity == Activity::Training || (run && (!watch || watch->done())))
    return &run->trainer().env().env(display_env);
  if (watch && !watch->done()) return watch.get();
  return nullptr;
}

void Session::Worker::apply_push(const PendingCommands& c) {
  Env* env = live_env();
  if (!env) return;
  if (c.release || !c.push) {
    env->set_push(std::nullopt);
    return;
  }
  env->set_push(*c.push);
}

void Session::Worker::do_probe(const InitialCondition& ic) {
  ModelPolicy* p = shown_policy();
  if (!p || check_start(config.task, ic)) {
    state.probe.reset();
    return;
  }
  auto probe = std::make_shared<Probe>();
  probe->start = ic;
  const auto o = start_observation(config.task, ic);
  float obs[2 * kObsSize];
  std::copy(o[0].begin(), o[0].end(), obs);
  std::copy(o[1].begin(), o[1].end(), obs + kObsSize);
  probe->action_q = p->action_values(obs);
  probe->controllers = p->controllers();
  probe->actions = p->meta().actions;
  state.probe = probe;
}

void Session::Worker::do_value_map(const ValueMapRequest& r) {
  if (r.kind == MapKind::None) {
    state.value_map.reset();
    last_map.reset();
    return;
  }
  // The same request on the same model: nothing to do. While the pose or the
  // networks change every step, at most four maps a second.
  const double now = now_s();
  if (last_map && *last_map == r && last_map_model == state.model_version) return;
  if (last_map && now - last_map_at < 0.25 && last_map->kind == r.kind) return;
  ModelPolicy* p = shown_policy();
  if (!p) return;
  auto map = std::make_shared<ValueMap>(compute_value_map(*p, config.task, r));
  map->model = state.model_version;
  state.value_map = map;
  last_map = r;
  last_map_model = state.model_version;
  last_map_at = now;
}

const EpisodeRecord* Session::Worker::find_record(uint64_t id) const {
  for (const auto* list : {&state.recorded, &state.failures})
    for (const auto& r : *list)
      if (r->id == id) return r.get();
  return nullptr;
}

// The policy shown becomes a copy of the training run's current networks.
void Session::Worker::use_run_policy() {
  policy = std::make_unique<ModelPolicy>(run->model_copy(), config.task);
  state.has_policy = true;
  state.model_source =
      "training run at " + std::to_string(run->trainer().interactions()) + " interactions";
  state.model_is_run = true;
}

void Session::Worker::do_branch(const BranchRequest& b) {
  const EpisodeRecord* rec = b.source ? b.source.get() : find_record(b.record);
  if (!rec) throw InputError("that episode is no longer in the replay list");
  if (!policy && !run) throw InputError("load a model or start training first: no policy to run");
  if (run) use_run_policy();
  const int k = std::clamp(b.step, 0, int(rec->tape.actions.size()));
  if (b.edited) {
    begin_watch(*b.edited, true);  // a new start at rest (InputError if invalid)
  } else {
    EnvTape head = rec->tape;
    head.actions.resize(size_t(k));
    head.pushes.erase(std::remove_if(head.pushes.begin(), head.pushes.end(),
                                     [&](const auto& p) { return p.first >= k; }),
                      head.pushes.end());
    auto env = std::make_unique<Env>(config.task, /*record_trajectory=*/true);
    env->restore(head);  // the exact state at step k, velocities and all
    watch = std::move(env);
    single_episode = true;
    // The branch carries the original's first k steps, then its own.
    EpisodeRecord live;
    live.frames = watch->trajectory();
    live.controllers = rec->controllers;
    live.actions = rec->actions;
    live.has_q = rec->has_q;
    const size_t per = size_t(rec->controllers * rec->actions);
    live.max_q.assign(rec->max_q.begin(),
                      rec->max_q.begin() + std::min<size_t>(size_t(k), rec->max_q.size()));
    live.action_q.assign(rec->action_q.begin(),
                         rec->action_q.begin() + std::min(size_t(k) * per, rec->action_q.size()));
    live.observations.assign(
        rec->observations.begin(),
        rec->observations.begin() + std::min(size_t(k) * 2 * kObsSize, rec->observations.size()));
    live.perturbed.assign(
        rec->perturbed.begin(),
        rec->perturbed.begin() + std::min<size_t>(size_t(k), rec->perturbed.size()));
    live.driven.assign(rec->driven.begin(),
                       rec->driven.begin() + std::min<size_t>(size_t(k), rec->driven.size()));
    for (const auto& t : rec->contacts)
      if (t.step <= k) live.contacts.push_back(t);
    wheel_last = -1;
    state.live = std::move(live);
    state.running_dq = delta_q(state.live.max_q);
    state.activity = Activity::Watching;
    next_tick = now_s();
  }
  // The live record is the branch from its first step (what it is called when it ends, too).
  state.live.branch_of = rec->id;
  state.live.branch_step = k;
  state.live.branch_edited = b.edited.has_value();
  state.status = "branch of episode #" + std::to_string(rec->id) + " at step " + std::to_string(k) +
                 (b.edited ? " from the edited placement, at rest (velocities zero)"
                           : ", from its exact state");
}

void Session::Worker::do_open_versions(const std::string& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::is_directory(path, ec))
    throw InputError("versions: " + path + " is not a run directory");
  std::vector<ModelVersion> list;
  for (const CheckpointDir& c : model_checkpoints(path))
    list.push_back({fs::path(c.path).filename().string(), c.path,
                    std::atoll(fs::path(c.path).filename().string().c_str() + 5)});
  for (const std::string& d : {run_best_dir(path), run_final_dir(path)})
    if (fs::exists(fs::path(d) / "model.json", ec))
      list.push_back(
          {fs::path(d).filename().string(), d, rodcarry::load_model(d).meta.interactions});
  if (list.empty())
    throw InputError("versions: " + path +
                     " has no checkpoints (checkpoints/step_<N>/, best/, final/)");
  state.versions = list;
  state.versions_run = path;
  state.version_curves.reset();
  version_models.clear();
  state.status = "versions of " + path + ": " + std::to_string(list.size()) + " models";
}

void Session::Worker::do_version_curves(const VersionRequest& r) {
  const EpisodeRecord* rec = find_record(r.record);
  if (!rec) return;
  auto curves = std::make_shared<VersionCurves>();
  curves->record = r.record;
  const int n = int(rec->observations.size() / (2 * kObsSize));
  for (int v : r.versions) {
    if (v < 0 || v >= int(state.versions.size())) continue;
    const std::string& path = state.versions[size_t(v)].path;
    auto& m = version_models[path];
    if (!m) m = std::make_unique<ModelPolicy>(rodcarry::load_model(path), config.task);
    std::vector<Decision> d(size_t(std::max(0, n)));
    if (n > 0) m->act(rec->observations.data(), n, nullptr, d.data());
    std::vector<std::array<float, 2>> q;
    for (const auto& x : d) q.push_back(x.max_q);
    curves->versions.push_back(v);
    curves->delta_q.push_back(m->controllers() == 2 ? delta_q(q) : 0.0);
    curves->max_q.push_back(std::move(q));
  }
  state.version_curves = curves;
}

void Session::Worker::begin_watch(const InitialCondition& start, bool single) {
  auto env = std::make_unique<Env>(config.task, /*record_trajectory=*/true);
  env->reset(start);  // throws InputError for an invalid start, nothing changed
  watch = std::move(env);
  single_episode = single;
  wheel_last = -1;
  start_name = "the placed start";
  state.live = EpisodeRecord{};
  state.live.frames = watch->trajectory();
  state.running_dq = 0;
  state.activity = Activity::Watching;
  if (run) state.status = "training paused while the policy runs from the placed start";
  next_tick = now_s();
}

void Session::Worker::watch_step() {
  if (!watch || !policy) {
    state.activity = Activity::Idle;
    return;
  }
  ++state.watch_steps;
  const auto o = watch->observe();
  float obs[2 * kObsSize];
  std::copy(o[0].begin(), o[0].end(), obs);
  std::copy(o[1].begin(), o[1].end(), obs + kObsSize);
  const std::vector<float> q = policy->action_values(obs);
  EpisodeRecord& live = state.live;
  live.observations.insert(live.observations.end(), obs, obs + 2 * kObsSize);
  live.perturbed.push_back(uint8_t(watch->push().has_value()));
  live.controllers = policy->controllers();
  live.actions = policy->meta().actions;
  live.has_q = true;
  live.action_q.insert(live.action_q.end(), q.begin(), q.end());
  // The policy's actions (a centralized joint action split into the robots'),
  // and the wheel's in place of one of them where a person drives.
  const GreedyDecision d = policy->layout().greedy(q.data());
  std::array<int, 2> actions = d.robot_actions;
  uint8_t driven = 0;
  if (state.wheel >= 0) {
    std::optional<int> a = wheel_action(state.wheel_input, wheel_last, watch->steps());
    if (!a && state.wheel_hold && wheel_last >= 0) a = wheel_last;
    if (a) {
      actions[size_t(state.wheel)] = *a;
      wheel_last = *a;
      driven = uint8_t(state.wheel + 1);
    }
  }
  live.driven.push_back(driven);
  state.last_actions = actions;
  const StepResult r = watch->step(actions);
  live.max_q.push_back(d.max_q);
  live.frames = watch->trajectory();
  for (const ContactPoint& c : watch->world().contact_points())
    live.contacts.push_back({int(live.frames.size()) - 1, c});
  state.running_dq = delta_q(live.max_q);
  if (r.terminated || r.truncated) {
    live.tape = watch->tape();
    // What the replay list calls it: the policy, whose model, and from where.
    std::string source = std::string("greedy ") + name_of(*state.algo) +
                         (state.model_is_run ? ", trained here" : "");
    if (single_episode && !live.branch_of) source += ", from " + start_name;
    std::string what = start_name;  // what the status says ended
    state.live.start = single_episode ? start_name : "";
    if (live.branch_of) {
      const std::string at =
          "#" + std::to_string(live.branch_of) + " at step " + std::to_string(live.branch_step);
      what = "the branch of " + at;
      source = "branch of " + at + (live.branch_edited ? " (edited start)" : "");
      state.live.start = source;
    }
    for (int robot = 1; robot <= 2; ++robot)
      if (std::count(live.driven.begin(), live.driven.end(), uint8_t(robot)))
        source += ", robot " + std::to_string(robot) + " driven by hand";
    finish_live(r.info.outcome == Outcome::Running ? Outcome::Timeout : r.info.outcome, source, 0,
                true);
    if (single_episode) {
      state.activity = Activity::Paused;  // keep the finished run on screen
      state.live = *state.recorded.back();
      state.status = what + " ended in " + outcome_name(state.recorded.back()->outcome) +
                     " after " + std::to_string(state.recorded.back()->steps) + " steps";
    } else {
      watch_new_episode();
    }
  }
  dirty = true;
}

void Session::Worker::finish_live(Outcome outcome, const std::string& source,
                                  int64_t training_episode, bool watched) {
  auto rec = std::make_shared<EpisodeRecord>(std::move(state.live));
  rec->outcome = outcome;
  rec->steps = int(rec->max_q.size());
  rec->source = source;
  rec->training_episode = training_episode;
  rec->id = next_record_id++;
  rec->distance = 0;
  for (size_t i = 1; i < rec->frames.size(); ++i)
    for (int r = 0; r < 2; ++r)
      rec->distance +=
          std::hypot(rec->frames[i].robots[size_t(r)].x - rec->frames[i - 1].robots[size_t(r)].x,
                     rec->frames[i].robots[size_t(r)].y - rec->frames[i - 1].robots[size_t(r)].y);
  rec->delta_q = delta_q(rec->max_q);
  state.recorded.push_back(rec);
  while (int(state.recorded.size()) > options.keep_recorded) state.recorded.pop_front();
  if (watched && outcome != Outcome::Success) {
    state.failures.push_back(rec);
    while (int(state.failures.size()) > options.keep_failures) state.failures.pop_front();
  }
  state.live = EpisodeRecord{};
  state.live.controllers = rec->controllers;
  state.live.actions = rec->actions;
}

void Session::Worker::publish(bool force) {
  const double now = now_s();
  if (!force && (!dirty || now - last_publish < options.publish_period)) return;
  auto snap = std::make_shared<Snapshot>(state);
  snap->version = state.version + 1;
  std::unique_lock<std::mutex> lock(snapshot_mutex, std::defer_lock);
  if (force)
    lock.lock();
  else if (!lock.try_lock())
    return;  // the UI is copying the pointer: next time
  published = std::move(snap);
  ++state.version;
  last_publish = now;
  dirty = false;
}

}  // namespace rodcarry
