#include "core/learn/run.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <unistd.h>

#include <cstdio>
#include <ctime>
#include <filesystem>

#include "core/learn/model_policy.h"
#include "core/sim/evaluator.h"

namespace rodcarry {

namespace fs = std::filesystem;

namespace {

constexpr int64_t kMaxSmallJson = 1 << 20;

bool path_exists(const fs::path& p) {
  std::error_code ec;
  return fs::exists(p, ec);
}

// The interactions a checkpoint directory records (-1 when unreadable).
int64_t checkpoint_interactions(const fs::path& dir) {
  try {
    const auto j = nlohmann::json::parse(read_file((dir / "trainer.json").string(), kMaxSmallJson, "trainer state"));
    return j.at("interactions").get<int64_t>();
  } catch (const std::exception&) {
    return -1;
  }
}

// Every checkpoint of a run, newest first: checkpoints/step_<N>/ and final/.
// One whose trainer.json cannot be read is ordered by its name's N.
std::vector<fs::path> checkpoints_newest_first(const fs::path& run) {
  std::vector<std::pair<int64_t, fs::path>> found;
  std::error_code ec;
  for (fs::directory_iterator it(run / "checkpoints", ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name.rfind("step_", 0) != 0 || name.find(".tmp.") != std::string::npos) continue;
    int64_t n = checkpoint_interactions(it->path());
    if (n < 0) n = std::atoll(name.c_str() + 5);
    found.push_back({n, it->path()});
  }
  if (path_exists(run / "final" / "trainer.json")) found.push_back({checkpoint_interactions(run / "final"), run / "final"});
  // Newest first; at equal counts final/ (written last) before its step_<N>.
  std::stable_sort(found.begin(), found.end(), [](const auto& a, const auto& b) {
    if (a.first != b.first) return a.first > b.first;
    return a.second.filename() == "final" && b.second.filename() != "final";
  });
  std::vector<fs::path> out;
  for (auto& f : found) out.push_back(f.second);
  return out;
}

bool holds_run(const fs::path& dir) { return path_exists(dir / "progress.csv") || path_exists(dir / "config.toml"); }

}  // namespace

std::string default_run_dir(const std::string& root, const std::string& prefix, Algo algo, uint64_t seed) {
  char stamp[32];
  const std::time_t now = std::time(nullptr);
  std::strftime(stamp, sizeof stamp, "%Y%m%d-%H%M%S", std::localtime(&now));
  std::string base = prefix + name_of(algo) + "__";
  if (prefix.empty()) base += std::to_string(seed) + "__";
  base += stamp;
  std::string dir = (fs::path(root) / base).string();
  for (int k = 2; path_exists(dir); ++k) dir = (fs::path(root) / (base + "-" + std::to_string(k))).string();
  return dir;
}

Run::Run(RunSetup setup, Config config, uint64_t seed)
    : setup_(std::move(setup)), config_(std::move(config)), seed_(seed) {}

Run::~Run() = default;

void Run::say(const std::string& text) const {
  if (setup_.say) setup_.say(text);
}

std::unique_ptr<Run> Run::create(const Config& config, uint64_t seed, RunSetup setup) {
  const fs::path dir(setup.dir);
  std::error_code ec;
  const auto st = fs::status(dir, ec);
  if (ec && ec != std::errc::no_such_file_or_directory) throw InputError("--out " + setup.dir + ": " + ec.message());
  if (fs::exists(st) && !fs::is_directory(st)) throw InputError("--out " + setup.dir + " is a file, not a directory");
  fs::create_directories(dir, ec);
  if (ec || ::access(dir.c_str(), W_OK) != 0) throw InputError("--out " + setup.dir + " is not writable");
  std::unique_ptr<Run> run(new Run(std::move(setup), config, seed));
  run->lock_ = DirLock(run->setup_.dir);  // a second trainer on this directory stops here
  if (holds_run(dir)) {
    // --force takes over a run none of whose checkpoints loads (killed
    // before its first, or damaged); one that can be continued is kept.
    bool intact = false;
    if (run->setup_.force)
      for (const fs::path& cp : checkpoints_newest_first(dir)) {
        try {
          Trainer probe(config, seed);
          probe.load_checkpoint(cp.string());
          intact = true;
          break;
        } catch (const InputError&) {
        }
      }
    if (!run->setup_.force || intact)
      throw InputError("--out " + run->setup_.dir + " already holds a run (continue it with --resume" +
                       std::string(intact ? ": it has an intact checkpoint" : ", or start it over with --force") + ")");
    run->say(run->setup_.dir + " holds a run with no checkpoint that loads: starting it over (--force)");
    for (const char* part : {"checkpoints", "final", "best"}) fs::remove_all(dir / part, ec);
  }
  remove_stale_temporaries(run->setup_.dir);
  write_file_atomically((dir / "config.toml").string(), to_toml(config));
  nlohmann::ordered_json j;
  j["seed"] = seed;
  j["algo"] = name_of(config.train.algo);
  j["format"] = 1;
  write_file_atomically((dir / "run.json").string(), j.dump(2) + "\n");
  run->trainer_ = std::make_unique<Trainer>(config, seed);
  run->open_progress({});
  run->next_checkpoint_ = config.train.checkpoint_every;
  run->next_select_ = config.train.select_every;
  return run;
}

std::unique_ptr<Run> Run::resume(RunSetup setup, const std::function<void(Config&)>& edit) {
  const fs::path dir(setup.dir);
  std::error_code ec;
  if (!fs::is_regular_file(dir / "config.toml", ec) || !path_exists(dir / "progress.csv"))
    throw InputError("--resume " + setup.dir + " is not a run directory (no config.toml and progress.csv)");
  DirLock lock(setup.dir);
  remove_stale_temporaries(setup.dir);
  if (fs::is_directory(dir / "checkpoints", ec)) remove_stale_temporaries((dir / "checkpoints").string());
  Config config = load_run_config((dir / "config.toml").string());
  const Config as_recorded = config;
  if (edit) edit(config);
  // A key given now (--set) that a resume may not change is refused here, by
  // name: the checkpoint's networks were trained with the recorded value.
  const std::vector<std::string> changed = config_differences(config, as_recorded);
  for (const std::string& d : changed)
    if (!resume_may_change(d.substr(0, d.find(' '))))
      throw InputError("--resume " + setup.dir + " cannot change " + d + ": a resume may change only " +
                       resumable_keys() + "; train a new run (--out) for the other value");
  validate(config);
  uint64_t seed = 0;
  bool have_seed = false;
  try {
    const auto j = nlohmann::json::parse(read_file((dir / "run.json").string(), kMaxSmallJson, "run"));
    seed = j.at("seed").get<uint64_t>();
    have_seed = true;
  } catch (const std::exception&) {
  }
  std::unique_ptr<Run> run(new Run(std::move(setup), config, seed));
  run->lock_ = std::move(lock);
  auto trainer = std::make_unique<Trainer>(config, seed);
  const auto candidates = checkpoints_newest_first(dir);
  std::string first_error;
  bool exact = true;
  for (const fs::path& cp : candidates) {
    try {
      exact = trainer->load_checkpoint(cp.string());
      run->resumed_from_ = cp.string();
      break;
    } catch (const ConfigContradiction&) {
      throw;
    } catch (const InputError& e) {
      if (first_error.empty()) first_error = e.what();
      run->say(std::string(e.what()) + "; trying the next older checkpoint");
      trainer = std::make_unique<Trainer>(config, seed);  // a failed load may have changed it
    }
  }
  std::vector<EpisodeRow> keep;
  if (run->resumed_from_.empty() && !candidates.empty())
    throw InputError("--resume " + run->setup_.dir + ": none of its checkpoints loads (the newest: " + first_error +
                     "); start it over with --out " + run->setup_.dir + " --force");
  if (run->resumed_from_.empty()) {
    if (!have_seed)
      throw InputError("--resume " + run->setup_.dir + " has no intact checkpoint and no run.json to start over from; " +
                       "start it again with --out " + run->setup_.dir + " --force");
    run->say(run->setup_.dir + " has no intact checkpoint: starting the run over (seed " + std::to_string(seed) + ")");
  } else {
    run->seed_ = trainer->seed();
    // Rows after the checkpoint are dropped: their training state is gone.
    for (const EpisodeRow& r : read_progress((dir / "progress.csv").string(), trainer->episodes()))
      if (r.episode <= trainer->episodes()) keep.push_back(r);
  }
  // A shorter length than what is already trained would leave config.toml
  // describing a run that is not the one on disk: refused, nothing written.
  const TrainConfig& was = as_recorded.train;
  const auto refuse_shorter = [&](const char* key, int64_t asked, int64_t done, const char* what) {
    throw InputError("--resume " + run->setup_.dir + ": " + key + " " + std::to_string(asked) + " is fewer than the " +
                     std::to_string(done) + " " + what + " it has already trained; accepted: " +
                     std::to_string(done) + " or more");
  };
  if (config.train.episodes == 0 && config.train.steps != was.steps && config.train.steps < trainer->interactions())
    refuse_shorter("train.steps", config.train.steps, trainer->interactions(), "interactions");
  if (config.train.episodes > 0 && config.train.episodes != was.episodes &&
      config.train.episodes < trainer->episodes())
    refuse_shorter("train.episodes", config.train.episodes, trainer->episodes(), "episodes");
  run->trainer_ = std::move(trainer);
  // Only a run that trains on goes on differently (a complete one trains nothing).
  if (!exact && !run->done())
    run->say("resuming from " + run->resumed_from_ + " with a refilled replay memory (the checkpoint holds none): " +
             "the run goes on, but not exactly as it would have without the interruption");
  // Rewritten only when the resume changed a key (train.steps, say): a
  // resume that changes nothing leaves the file as it was.
  if (!changed.empty())
    write_file_atomically((dir / "config.toml").string(), to_toml(config));
  run->lag_changed_ = config.train.ensemble_lag != as_recorded.train.ensemble_lag;
  run->open_progress(keep);
  const TrainConfig& t = config.train;
  try {
    const auto j =
        nlohmann::json::parse(read_file((dir / "best" / "selection.json").string(), kMaxSmallJson, "selection"));
    run->best_rate_ = j.at("success_rate").get<double>();
    run->best_at_ = j.at("interactions").get<int64_t>();
  } catch (const std::exception&) {
  }
  const int64_t n = run->trainer_->interactions();
  run->next_checkpoint_ = (n / t.checkpoint_every + 1) * t.checkpoint_every;
  if (t.select_every > 0) run->next_select_ = (n / t.select_every + 1) * t.select_every;
  run->last_checkpoint_ = run->resumed_from_.empty() ? -1 : n;
  return run;
}

void Run::open_progress(const std::vector<EpisodeRow>& keep) {
  const fs::path csv = fs::path(setup_.dir) / "progress.csv";
  std::string text = progress_header() + "\n";
  for (const EpisodeRow& r : keep) {
    text += progress_line(r) + "\n";
    last100_.push_back(r.success);
    if (last100_.size() > 100) last100_.erase(last100_.begin());
  }
  write_file_atomically(csv.string(), text);
  progress_ = AppendFile(csv.string());
}

double Run::success100() const {
  if (last100_.empty()) return 0;
  double s = 0;
  for (int x : last100_) s += x;
  return s / double(last100_.size());
}

void Run::step() {
  trainer_->step();
  recent_success100_.clear();
  if (!trainer_->recent().empty()) {
    std::string lines;
    for (const EpisodeRow& r : trainer_->recent()) {
      lines += progress_line(r) + "\n";
      last100_.push_back(r.success);
      if (last100_.size() > 100) last100_.erase(last100_.begin());
      recent_success100_.push_back(float(success100()));
    }
    progress_.append(lines);
  }
  const TrainConfig& t = config_.train;
  if (trainer_->interactions() >= next_checkpoint_) {
    checkpoint_named(next_checkpoint_);
    next_checkpoint_ += t.checkpoint_every;
  }
  if (t.select_every > 0 && trainer_->interactions() >= next_select_) {
    validate_now();
    next_select_ += t.select_every;
  }
}

void Run::checkpoint_named(int64_t n) {
  progress_.sync();
  save_checkpoint_to((fs::path(setup_.dir) / "checkpoints" / ("step_" + std::to_string(n))).string());
  last_checkpoint_ = trainer_->interactions();
}

void Run::checkpoint() {
  if (last_checkpoint_ == trainer_->interactions()) return;
  checkpoint_named(trainer_->interactions());
}

void Run::save_checkpoint_to(const std::string& target, bool final_model) {
  std::error_code ec;
  fs::create_directories(fs::path(target).parent_path(), ec);
  const std::string staged = target + ".tmp." + std::to_string(::getpid());
  fs::remove_all(staged, ec);
  try {
    trainer_->save_checkpoint(staged);
    if (final_model && config_.train.ensemble_lag > 0) add_ensemble_member(staged);
    replace_directory(staged, target);
  } catch (...) {
    fs::remove_all(staged, ec);
    throw;
  }
  // Only the newest checkpoint keeps the replay memory (it is large): an
  // older one still resumes, with a refilled memory.
  for (const fs::path& cp : checkpoints_newest_first(setup_.dir))
    if (cp != fs::path(target))
      for (int l = 0; l < 2; ++l) fs::remove(cp / ("memory" + std::to_string(l) + ".bin"), ec);
}

void Run::add_ensemble_member(const std::string& staged) {
  const int64_t lag = config_.train.ensemble_lag;
  const int64_t want = trainer_->interactions() - lag;
  const std::string why = "train.ensemble_lag " + std::to_string(lag) + ": ";
  bool any_old_enough = false;
  // The newest checkpoint old enough that loads; a damaged one is reported
  // and the next older is tried, as a resume does.
  for (const fs::path& cp : checkpoints_newest_first(setup_.dir)) {
    const int64_t n = checkpoint_interactions(cp);
    if (cp.filename() == "final" || n < 0 || n > want) continue;
    any_old_enough = true;
    try {
      std::vector<LoadedModel> parts;
      parts.push_back(load_model(staged));
      parts.push_back(load_model(cp.string()));
      LoadedModel e = ensemble_of(std::move(parts), {"final/", cp.string()});
      save_model(staged, e.meta, e.nets);
      say("final/ is the ensemble of the final network and the one of " + cp.string() + " (" + std::to_string(n) +
          " interactions)");
      return;
    } catch (const InputError& err) {
      say(why + std::string(err.what()) + "; trying the next older checkpoint");
    }
  }
  if (any_old_enough)
    say(why + "none of the checkpoints that much older loads, so final/ is the final network alone");
  else
    say(why + "no checkpoint is that much older than the final network (" + std::to_string(trainer_->interactions()) +
        " interactions), so final/ is the final network alone");
}

void Run::validate_now() {
  const TrainConfig& t = config_.train;
  ModelPolicy policy(trainer_->model_copy(), config_.task);
  EvalOptions opt;
  opt.trials = t.select_trials;
  opt.seed = uint64_t(t.select_seed);
  opt.distribution = t.starts;
  opt.stop = setup_.stop;
  const EvalResult r = evaluate(config_.task, policy, opt);
  if (r.stopped) return;  // a signal: no verdict from a partial validation
  last_validated_ = trainer_->interactions();
  const bool better = r.success_rate > best_rate_;
  if (better) {
    best_rate_ = r.success_rate;
    best_at_ = trainer_->interactions();
    const std::string target = (fs::path(setup_.dir) / "best").string();
    const std::string staged = target + ".tmp." + std::to_string(::getpid());
    std::error_code ec;
    fs::remove_all(staged, ec);
    try {
      trainer_->save(staged);
      nlohmann::ordered_json j;
      j["interactions"] = best_at_;
      j["success_rate"] = best_rate_;
      j["trials"] = t.select_trials;
      j["seed"] = t.select_seed;
      j["starts"] = name_of(t.starts);
      write_file_atomically((fs::path(staged) / "selection.json").string(), j.dump(2) + "\n");
      replace_directory(staged, target);
    } catch (...) {
      fs::remove_all(staged, ec);
      throw;
    }
  }
  char buf[256];
  std::snprintf(buf, sizeof buf, "validation at step %lld: greedy success %.3f on %d %s starts (seed %lld)%s",
                (long long)trainer_->interactions(), r.success_rate, t.select_trials, name_of(t.starts),
                (long long)t.select_seed, better ? ", best so far" : "");
  say(buf);
}

bool train_run(const Config& config, uint64_t seed, RunSetup setup, const std::function<void(const Run&)>& progress) {
  const fs::path dir(setup.dir);
  std::unique_ptr<Run> run;
  if (holds_run(dir) && !checkpoints_newest_first(dir).empty()) {
    run = Run::resume(setup, [&](Config& c) {
      c.train.steps = config.train.steps;
      c.train.episodes = config.train.episodes;
    });
    if (progress) progress(*run);  // where it stands before any step (all of it, for a complete run)
    if (run->done() && !run->final_outdated()) return true;  // complete
  } else {
    setup.force = true;  // a run killed before its first checkpoint starts over
    run = Run::create(config, seed, setup);
  }
  while (!run->done() && !(setup.stop && setup.stop->load())) {
    run->step();
    if (progress && !run->recent().empty()) progress(*run);
  }
  const bool stopped = setup.stop && setup.stop->load();
  run->finish(stopped);
  return !stopped;
}

bool Run::final_outdated() const {
  if (!done() || resumed_from_.empty()) return false;
  return lag_changed_ || resumed_from_ != (fs::path(setup_.dir) / "final").string();
}

void Run::rewrite_final() {
  save_checkpoint_to((fs::path(setup_.dir) / "final").string(), /*final_model=*/true);
}

void Run::finish(bool interrupted) {
  progress_.sync();
  if (interrupted) checkpoint();
  save_checkpoint_to((fs::path(setup_.dir) / "final").string(), /*final_model=*/true);
  const TrainConfig& t = config_.train;
  const bool stopping = setup_.stop && setup_.stop->load();
  if (t.select_every > 0 && !interrupted && !stopping && trainer_->interactions() != last_validated_) validate_now();
}

}  // namespace rodcarry
