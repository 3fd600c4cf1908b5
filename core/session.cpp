#include "core/starts.h"
#include "core/session.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <filesystem>
#include <fstream>

#include "core/atomic_file.h"
#include "core/checkpoint.h"
#include "core/error.h"
#include "core/model_policy.h"

namespace rodcarry {

namespace {
double now_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}
Frame frame_of(const WorldState& s) { return {{s.robots[0].pose, s.robots[1].pose}, s.rod.pose}; }
}  // namespace

const char* activity_name(Activity a) {
  switch (a) {
    case Activity::Idle: return "idle";
    case Activity::Watching: return "watching";
    case Activity::Training: return "training";
    case Activity::Paused: return "paused";
  }
  return "?";
}

Session::Session(const Config& config, SessionOptions options) : config_(config), options_(std::move(options)) {
  watch_seed_ = options_.seed * 1000003ULL;
  published_ = std::make_shared<Snapshot>(state_);
}

Session::~Session() { stop(); }

void Session::load_model(const std::string& path) {
  LoadedModel m = rodcarry::load_model(path);
  for (auto& n : m.nets) n->eval();
  state_.algo = m.meta.algorithm;
  policy_ = std::make_unique<ModelPolicy>(std::move(m), config_.task);
  state_.has_policy = true;
  state_.model_source = path;
  state_.status = "loaded " + path + " (" + state_.algo + ")";
}

void Session::start() {
  if (thread_.joinable()) return;
  quit_ = false;
  if (policy_) {
    Rng rng(watch_seed_++, 0);
    begin_watch(draw_start(config_.task, StartDistribution::Any, rng), false);
  }
  publish(true);
  thread_ = std::thread([this] { loop(); });
}

void Session::stop() {
  if (!thread_.joinable()) return;
  quit_ = true;
  thread_.join();
}

std::shared_ptr<const Snapshot> Session::snapshot() const {
  std::lock_guard<std::mutex> lock(snapshot_mutex_);
  return published_;
}

void Session::loop() {
  rate_t0_ = now_s();
  next_tick_ = now_s();
  while (!quit_) {
    take_commands();
    switch (state_.activity) {
      case Activity::Training:
        try {
          train_step();
        } catch (const TrainingDiverged& e) {
          // The last checkpoint stands; final/ is not written from bad weights.
          trainer_.reset();
          state_.has_trainer = false;
          state_.activity = policy_ ? Activity::Paused : Activity::Idle;
          state_.status = std::string("training stopped: ") + e.what();
          dirty_ = true;
        }
        break;
      case Activity::Watching: watch_step(); break;
      case Activity::Idle:
      case Activity::Paused: std::this_thread::sleep_for(std::chrono::milliseconds(4)); break;
    }
    publish(false);
    if (state_.activity == Activity::Training || state_.activity == Activity::Watching) pace();
  }
  if (trainer_) {
    save_run_checkpoint(true);
    state_.status = "stopped; checkpoint saved in " + state_.run_dir;
  }
  publish(true);
}

void Session::pace() {
  if (state_.speed <= 0) return;  // as fast as possible
  const double period = config_.task.control_period / state_.speed;
  next_tick_ += period;
  const double now = now_s();
  if (next_tick_ < now - 0.25) next_tick_ = now;  // fell behind: do not race to catch up
  // Sleep in short slices so a quit is seen at once.
  while (!quit_ && now_s() < next_tick_)
    std::this_thread::sleep_for(std::chrono::duration<double>(std::min(0.01, next_tick_ - now_s())));
}

void Session::take_commands() {
  PendingCommands c;
  {
    std::unique_lock<std::mutex> lock(commands_mutex_, std::try_to_lock);
    if (!lock.owns_lock()) return;  // the UI is writing: take them next time
    c = pending_;
    pending_ = PendingCommands{};
  }
  apply(c);
}

void Session::apply(PendingCommands& c) {
  try {
    if (c.speed) {
      state_.speed = std::max(0.0, *c.speed);
      next_tick_ = now_s();
      dirty_ = true;
    }
    if (c.stop && trainer_) stop_training();
    if (c.reset) {
      if (trainer_) stop_training();
      clear_history();
      state_.recorded.clear();
      state_.interactions = state_.episodes = 0;
      if (policy_) {
        Rng rng(watch_seed_++, 0);
        begin_watch(draw_start(config_.task, StartDistribution::Any, rng), false);
      } else {
        state_.activity = Activity::Idle;
      }
      state_.status = "reset";
    }
    if (c.load_model) {
      if (trainer_) throw InputError("stop the training run before loading a model");
      load_model(*c.load_model);
      Rng rng(watch_seed_++, 0);
      begin_watch(draw_start(config_.task, StartDistribution::Any, rng), false);
    }
    if (c.start_training) {
      if (trainer_) throw InputError("a training run is already going; stop it first");
      start_training(*c.start_training);
    }
    if (c.save_model) {
      if (trainer_) {
        trainer_->save(*c.save_model);
      } else if (policy_) {
        save_model(*c.save_model, policy_->model().meta, policy_->model().nets);
      } else {
        throw InputError("there is no model to save");
      }
      state_.status = "saved the model in " + *c.save_model;
    }
    if (c.run_from) {
      if (!policy_ && !trainer_) throw InputError("load a model or start training first: no policy to run");
      if (trainer_) {
        policy_ = std::make_unique<ModelPolicy>(trainer_->model_copy(), config_.task);
        state_.has_policy = true;
        state_.model_source = "training run at " + std::to_string(trainer_->interactions()) + " interactions";
      }
      begin_watch(*c.run_from, true);  // throws InputError for an invalid start
      state_.status = "running the " + state_.algo + " policy greedily from the placed start";
    }
    if (c.pause && (state_.activity == Activity::Training || state_.activity == Activity::Watching)) {
      state_.activity = Activity::Paused;
      state_.status = "paused";
    }
    if (c.resume && state_.activity != Activity::Training) {
      if (trainer_) {
        state_.activity = Activity::Training;
        display_env_ = trainer_->env().size() - 1;
        state_.live = EpisodeRecord{};
        state_.status = "training";
      } else if (policy_) {
        if (!watch_ || watch_->done()) {
          Rng rng(watch_seed_++, 0);
          begin_watch(draw_start(config_.task, StartDistribution::Any, rng), false);
        }
        state_.activity = Activity::Watching;
        state_.status = "watching the greedy policy";
      }
      next_tick_ = now_s();
    }
    if (c.single_step && state_.activity == Activity::Paused) {
      if (trainer_ && (!watch_ || watch_->done() || !single_episode_)) train_step();
      else if (watch_ && !watch_->done()) watch_step();
      if (state_.activity != Activity::Idle) state_.activity = Activity::Paused;
    }
  } catch (const std::exception& e) {
    state_.status = std::string("error: ") + e.what();
  }
  dirty_ = true;
}

void Session::start_training(const std::string& algo) {
  namespace fs = std::filesystem;
  Config cfg = config_;
  cfg.train.algo = algo;
  validate(cfg);
  std::string dir = options_.run_dir;
  if (dir.empty()) {
    char stamp[32];
    const std::time_t now = std::time(nullptr);
    std::strftime(stamp, sizeof stamp, "%Y%m%d-%H%M%S", std::localtime(&now));
    dir = (fs::path(options_.runs_root) / ("gui__" + algo + "__" + stamp)).string();
  }
  if (fs::exists(fs::path(dir) / "progress.csv")) throw InputError(dir + " already holds a run");
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw InputError("cannot create the run directory " + dir + ": " + ec.message());
  write_file_atomically((fs::path(dir) / "config.toml").string(), to_toml(cfg));
  csv_path_ = (fs::path(dir) / "progress.csv").string();
  {
    std::ofstream csv(csv_path_, std::ios::trunc);
    csv << progress_header() << "\n";
  }
  trainer_ = std::make_unique<Trainer>(cfg, options_.seed);
  options_.run_dir.clear();  // a second run gets its own directory
  next_checkpoint_ = cfg.train.checkpoint_every;
  state_.run_dir = dir;
  state_.algo = algo;
  state_.has_trainer = true;
  state_.activity = Activity::Training;
  state_.speed = 0;  // a new run trains as fast as it can; the speed control slows it
  clear_history();
  display_env_ = trainer_->env().size() - 1;  // the demonstrating envs come first
  state_.live = EpisodeRecord{};
  rate_t0_ = now_s();
  rate_i0_ = 0;
  state_.status = "training " + algo + " in " + dir;
}

void Session::clear_history() {
  state_.avg_return.clear();
  state_.success100.clear();
  state_.loss_hist.clear();
  state_.epsilon_hist.clear();
  state_.delta_q.clear();
  last100_.clear();
}

void Session::save_run_checkpoint(bool final_too) {
  namespace fs = std::filesystem;
  if (!trainer_) return;
  if (!csv_pending_.empty()) {
    std::ofstream csv(csv_path_, std::ios::app);
    for (const auto& l : csv_pending_) csv << l << "\n";
    csv_pending_.clear();
  }
  const std::string n = std::to_string(trainer_->interactions());
  trainer_->save_checkpoint((fs::path(state_.run_dir) / "checkpoints" / ("step_" + n)).string());
  if (final_too) trainer_->save_checkpoint((fs::path(state_.run_dir) / "final").string());
}

void Session::stop_training() {
  save_run_checkpoint(true);
  // The trained networks become the greedy policy on screen.
  policy_ = std::make_unique<ModelPolicy>(trainer_->model_copy(), config_.task);
  state_.has_policy = true;
  state_.model_source = state_.run_dir + "/final";
  trainer_.reset();
  state_.has_trainer = false;
  state_.status = "training stopped; model saved in " + state_.run_dir + "/final";
  Rng rng(watch_seed_++, 0);
  begin_watch(draw_start(config_.task, StartDistribution::Any, rng), false);
}

void Session::train_step() {
  Trainer& t = *trainer_;
  const int d = display_env_;
  if (state_.live.frames.empty()) state_.live.frames.push_back(frame_of(t.env().env(d).state()));
  const bool demo = t.demonstration(d);
  t.step();  // throws TrainingDiverged: handled below through the status
  for (const auto& r : t.recent()) {
    csv_pending_.push_back(progress_line(r));
    last100_.push_back(r.success);
    if (last100_.size() > 100) last100_.erase(last100_.begin());
    double rate = 0;
    for (int s : last100_) rate += s;
    state_.avg_return.push_back(float(r.avg_return));
    state_.success100.push_back(float(rate / double(last100_.size())));
    state_.loss_hist.push_back(float(r.loss));
    state_.epsilon_hist.push_back(float(r.epsilon));
    state_.delta_q.push_back(float(r.delta_q));
  }
  if (csv_pending_.size() > 50) {
    std::ofstream csv(csv_path_, std::ios::app);
    for (const auto& l : csv_pending_) csv << l << "\n";
    csv_pending_.clear();
  }
  // The displayed env: its Q-values at the observation it acted on.
  EpisodeRecord& live = state_.live;
  live.controllers = t.controllers();
  live.actions = t.actions();
  live.has_q = true;
  const std::vector<float> q = t.paper_q(d);
  const std::vector<int> a = t.chosen(d);
  live.action_q.insert(live.action_q.end(), q.begin(), q.end());
  std::array<float, 2> mq{};
  for (int c = 0; c < live.controllers; ++c)
    mq[size_t(c)] = *std::max_element(q.begin() + c * live.actions, q.begin() + (c + 1) * live.actions);
  if (live.controllers == 1) mq[1] = mq[0];
  live.max_q.push_back(mq);
  double dq = 0;
  for (const auto& m : live.max_q) dq += std::abs(m[0] - m[1]);
  state_.running_dq = dq / double(live.max_q.size());
  if (live.controllers == 1) state_.last_actions = {a[0] / kActions, a[0] % kActions};
  else state_.last_actions = {a[0], a[1]};
  const VecEnv& v = t.env();
  const bool ended = v.terminated()[size_t(d)] || v.truncated()[size_t(d)];
  if (ended) {
    live.frames.push_back(v.ended_frame(d));
    const Outcome o = v.infos()[size_t(d)].outcome;
    finish_live(o == Outcome::Running ? Outcome::Timeout : o,
                demo ? "scripted demonstration" : "training episode, ε = " + std::to_string(t.epsilon()).substr(0, 5));
    state_.live.frames.push_back(frame_of(t.env().env(d).state()));
  } else {
    live.frames.push_back(frame_of(t.env().env(d).state()));
  }
  state_.interactions = t.interactions();
  state_.episodes = t.episodes();
  state_.epsilon = t.epsilon();
  if (!t.recent().empty()) state_.loss = t.recent().back().loss;
  const double now = now_s();
  if (now - rate_t0_ > 1.0) {
    state_.steps_per_s = double(t.interactions() - rate_i0_) / (now - rate_t0_);
    rate_t0_ = now;
    rate_i0_ = t.interactions();
  }
  if (t.interactions() >= next_checkpoint_) {
    save_run_checkpoint(false);
    next_checkpoint_ += config_.train.checkpoint_every;
  }
  if (t.done()) {
    stop_training();
    state_.status = "training finished; model saved in " + state_.run_dir + "/final";
  }
  dirty_ = true;
}

void Session::begin_watch(const InitialCondition& start, bool single) {
  auto env = std::make_unique<Env>(config_.task, /*record_trajectory=*/true);
  env->reset(start);  // throws InputError for an invalid start, nothing changed
  watch_ = std::move(env);
  single_episode_ = single;
  state_.live = EpisodeRecord{};
  state_.live.frames = watch_->trajectory();
  state_.running_dq = 0;
  state_.activity = Activity::Watching;
  if (trainer_) state_.status = "training paused while the policy runs from the placed start";
  next_tick_ = now_s();
}

void Session::watch_step() {
  if (!watch_ || !policy_) {
    state_.activity = Activity::Idle;
    return;
  }
  const auto o = watch_->observe();
  float obs[2 * kObsSize];
  std::copy(o[0].begin(), o[0].end(), obs);
  std::copy(o[1].begin(), o[1].end(), obs + kObsSize);
  const std::vector<float> q = policy_->action_values(obs);
  EpisodeRecord& live = state_.live;
  live.controllers = policy_->controllers();
  live.actions = policy_->meta().actions;
  live.has_q = true;
  live.action_q.insert(live.action_q.end(), q.begin(), q.end());
  std::array<int, 2> best{};
  std::array<float, 2> mq{};
  for (int c = 0; c < live.controllers; ++c) {
    const auto it = std::max_element(q.begin() + c * live.actions, q.begin() + (c + 1) * live.actions);
    best[size_t(c)] = int(it - (q.begin() + c * live.actions));
    mq[size_t(c)] = *it;
  }
  StepResult r;
  if (live.controllers == 1) {
    mq[1] = mq[0];
    state_.last_actions = {best[0] / kActions, best[0] % kActions};
    r = watch_->step_joint(best[0]);
  } else {
    state_.last_actions = best;
    r = watch_->step(best);
  }
  live.max_q.push_back(mq);
  live.frames = watch_->trajectory();
  double dq = 0;
  for (const auto& m : live.max_q) dq += std::abs(m[0] - m[1]);
  state_.running_dq = dq / double(live.max_q.size());
  if (r.terminated || r.truncated) {
    finish_live(r.info.outcome == Outcome::Running ? Outcome::Timeout : r.info.outcome, "greedy " + state_.algo);
    if (single_episode_) {
      state_.activity = Activity::Paused;  // keep the finished run on screen
      state_.live = *state_.recorded.back();
      state_.status = std::string("the placed start ended in ") + outcome_name(state_.recorded.back()->outcome) +
                      " after " + std::to_string(state_.recorded.back()->steps) + " steps";
    } else {
      Rng rng(watch_seed_++, 0);
      begin_watch(draw_start(config_.task, StartDistribution::Any, rng), false);
    }
  }
  dirty_ = true;
}

void Session::finish_live(Outcome outcome, const std::string& source) {
  auto rec = std::make_shared<EpisodeRecord>(std::move(state_.live));
  rec->outcome = outcome;
  rec->steps = int(rec->max_q.size());
  rec->source = source;
  rec->distance = 0;
  for (size_t i = 1; i < rec->frames.size(); ++i)
    for (int r = 0; r < 2; ++r)
      rec->distance += std::hypot(rec->frames[i].robots[size_t(r)].x - rec->frames[i - 1].robots[size_t(r)].x,
                                  rec->frames[i].robots[size_t(r)].y - rec->frames[i - 1].robots[size_t(r)].y);
  double dq = 0;
  for (const auto& m : rec->max_q) dq += std::abs(m[0] - m[1]);
  rec->delta_q = rec->max_q.empty() ? 0 : dq / double(rec->max_q.size());
  state_.recorded.push_back(rec);
  while (int(state_.recorded.size()) > options_.keep_recorded) state_.recorded.pop_front();
  state_.live = EpisodeRecord{};
  state_.live.controllers = rec->controllers;
  state_.live.actions = rec->actions;
}

void Session::publish(bool force) {
  const double now = now_s();
  if (!force && (!dirty_ || now - last_publish_ < options_.publish_period)) return;
  auto snap = std::make_shared<Snapshot>(state_);
  snap->version = state_.version + 1;
  std::unique_lock<std::mutex> lock(snapshot_mutex_, std::defer_lock);
  if (force) lock.lock();
  else if (!lock.try_lock()) return;  // the UI is copying the pointer: next time
  published_ = std::move(snap);
  ++state_.version;
  last_publish_ = now;
  dirty_ = false;
}

}  // namespace rodcarry
