#include "core/learn/run.h"

#include <algorithm>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <optional>

#include "core/learn/checkpoint.h"
#include "core/sim/rng.h"
#include "core/sim/run_dir.h"

namespace rodcarry {

namespace fs = std::filesystem;

std::string default_run_dir(const std::string& root, const std::string& prefix, Algo algo,
                            uint64_t seed) {
  char stamp[32];
  const std::time_t now = std::time(nullptr);
  std::strftime(stamp, sizeof stamp, "%Y%m%d-%H%M%S", std::localtime(&now));
  std::string base = prefix + name_of(algo) + "__";
  if (prefix.empty()) base += std::to_string(seed) + "__";
  base += stamp;
  std::string dir = (fs::path(root) / base).string();
  for (int k = 2; dir_kind(dir) != DirKind::Missing; ++k)
    dir = (fs::path(root) / (base + "-" + std::to_string(k))).string();
  return dir;
}

uint64_t member_seed(uint64_t seed, int k) {
  return k == 0 ? seed : Rng(seed, 0x6d656d62ULL + uint64_t(k)).next();
}

namespace {

std::vector<std::unique_ptr<Trainer>> make_members(const Config& config, uint64_t seed) {
  std::vector<std::unique_ptr<Trainer>> m;
  for (int k = 0; k < member_count(config.train); ++k)
    m.push_back(std::make_unique<Trainer>(config, member_seed(seed, k)));
  return m;
}

// Does any checkpoint of the run in `dir` resume? Loaded as a resume would:
// with its own config.toml and seed (the defaults may differ from what
// it was trained with).
bool has_intact_checkpoint(const std::string& dir, const Config& config, uint64_t seed) {
  Config recorded = config;
  try {
    recorded = load_run_config(run_config_path(dir));
  } catch (const std::exception&) {
  }
  uint64_t recorded_seed = seed;
  try {
    if (auto r = read_run_record(dir)) recorded_seed = r->seed;
  } catch (const InputError&) {
  }
  for (const CheckpointDir& cp : list_checkpoints(dir)) {
    try {
      auto probe = make_members(recorded, recorded_seed);
      load_members(probe, cp.path);
      return true;
    } catch (const ConfigContradiction&) {
      return true;  // it loads, but not with its config.toml: --resume says why
    } catch (const InputError&) {
    }
  }
  return false;
}

// The run in `dir` holds something a start-over in place would lose: a
// checkpoint folder, final/ or best/.
bool holds_models(const std::string& dir) {
  return !list_checkpoints(dir).empty() || !model_checkpoints(dir).empty() ||
         dir_kind(run_checkpoints_dir(dir)) == DirKind::Other ||
         dir_kind(run_final_dir(dir)) != DirKind::Missing ||
         dir_kind(run_best_dir(dir)) != DirKind::Missing;
}

}  // namespace

Run::Run(RunSetup setup, Config config, uint64_t seed)
    : setup_(std::move(setup)), config_(std::move(config)), seed_(seed) {}

Run::~Run() = default;  // members_ lets a running chunk finish first

void Run::say(const std::string& text) const {
  if (setup_.say) setup_.say(text);
}

std::vector<std::unique_ptr<Trainer>> Run::new_members() const {
  return make_members(config_, seed_);
}

LoadedModel Run::model_copy() {
  if (members_.size() == 1) return members_[0].model_copy();
  members_.interrupt_chunks();  // no member's networks change while they are copied
  std::vector<LoadedModel> parts;
  for (size_t k = 0; k < members_.size(); ++k) parts.push_back(members_[k].model_copy());
  return members_ensemble(std::move(parts));
}

void Run::save_model_to(const std::string& dir) {
  if (members_.size() == 1) return members_[0].save(dir);
  LoadedModel m = model_copy();
  save_model(dir, m.meta, m.nets);
}

void Run::take_over(const Config& config, uint64_t seed) {
  const std::string& dir = setup_.dir;
  // --force takes over a run none of whose checkpoints loads (killed before
  // its first, or damaged); one that can be continued is kept.
  if (has_intact_checkpoint(dir, config, seed))
    throw InputError("--out " + dir +
                     " already holds a run (continue it with --resume: it has an intact "
                     "checkpoint)");
  const bool models = holds_models(dir);
  if (!setup_.force && !models)
    throw InputError("--out " + dir +
                     " already holds a run (continue it with --resume, which starts it over from "
                     "its seed, or start it over with --force)");
  if (!setup_.force)
    throw InputError("--out " + dir +
                     " already holds a run none of whose checkpoints resumes (start it over with "
                     "--force, which moves it to " +
                     dir + ".replaced-<time> first, or give another --out)");
  if (!models) {
    say(dir + " holds a run with no checkpoint nor model: starting it over (--force)");
    return;  // its config.toml, run.json and progress.csv are written anew
  }
  const std::string aside = move_run_aside(dir);
  make_out_dir("--out", dir);
  lock_ = DirLock(dir);
  say(dir + " holds a run with no checkpoint that resumes: it is moved to " + aside +
      " (nothing in it deleted), and the run starts over in " + dir + " (--force)");
}

std::unique_ptr<Run> Run::create(const Config& asked, uint64_t seed, RunSetup setup) {
  const Config config = resolved(asked);  // its config.toml names the learner's own values
  const DirKind kind = dir_kind(setup.dir);
  make_out_dir("--out", setup.dir);  // a file, the root: refused (nothing to create for those)
  if (kind == DirKind::Other)
    throw InputError("--out " + setup.dir +
                     " is not empty and holds no run (no run.json); accepted: a new or empty "
                     "directory, or a run of rodcarry's");
  std::unique_ptr<Run> run(new Run(std::move(setup), config, seed));
  run->lock_ = DirLock(run->setup_.dir);  // a second trainer on this directory stops here
  try {
    if (kind == DirKind::Run) run->take_over(config, seed);
  } catch (...) {
    run->lock_.discard();
    throw;
  }
  const std::string& dir = run->setup_.dir;
  // The members (their replay memories are the large allocation) before any
  // file: a run that cannot be made (out of memory) leaves the directory as
  // it found it.
  try {
    run->members_ = Members(run->new_members(), config.train.torch_threads);
  } catch (...) {
    run->lock_.discard();
    std::error_code ec;
    if (kind == DirKind::Missing) fs::remove(dir, ec);  // made by make_out_dir, still empty
    throw;
  }
  remove_stale_temporaries(dir);
  // run.json first: from here on the directory is a run, whatever stops it.
  RunRecord record;
  record.seed = seed;
  record.algo = name_of(config.train.algo);
  record.members = config.train.members > 1 ? config.train.members : 1;
  for (int k = 0; k < config.train.members && config.train.members > 1; ++k)
    record.member_seeds.push_back(member_seed(seed, k));
  write_run_record(dir, record);
  run->record_ = record;
  run->has_record_ = true;
  write_file_atomically(run_config_path(dir), to_toml(config));
  run->selection_ = Selection(dir, config, run->setup_.stop);
  run->open_progress({});
  run->next_checkpoint_ = config.train.checkpoint_every;
  run->next_select_ = config.train.select_every;
  return run;
}

namespace {

// The config a resume of `dir` trains with: its config.toml changed by
// `edit`, refusing a change a resume may not make. `as_recorded` gets the
// file's.
Config resume_config(const std::string& dir, const std::function<void(Config&)>& edit,
                     Config& as_recorded, std::vector<std::string>& changed) {
  Config config = load_run_config(run_config_path(dir));
  as_recorded = config;
  if (edit) edit(config);
  config = resolved(config);
  // A key given now (--set) that a resume may not change is refused here, by
  // name: the checkpoint's networks were trained with the recorded value.
  changed = config_differences(config, as_recorded);
  for (const std::string& d : changed)
    if (!resume_may_change(d.substr(0, d.find(' '))))
      throw InputError("--resume " + dir + " cannot change " + d + ": a resume may change only " +
                       resumable_keys() + "; train a new run (--out) for the other value");
  validate(config);
  return config;
}

}  // namespace

std::unique_ptr<Run> Run::resume(RunSetup setup, const std::function<void(Config&)>& edit) {
  const std::string dir = setup.dir;
  if (dir_kind(dir) != DirKind::Run)
    throw InputError("--resume " + dir +
                     " is not a run directory (no run.json, nor config.toml and progress.csv)");
  std::error_code ec;
  if (!fs::is_regular_file(run_config_path(dir), ec))
    throw InputError("--resume " + dir +
                     " has no config.toml (it was stopped as it began): start it over with "
                     "--out " +
                     dir + " --force");
  DirLock lock(dir);
  try {
    std::unique_ptr<Run> run = resume_locked(std::move(setup), edit);
    run->lock_ = std::move(lock);
    return run;
  } catch (...) {
    lock.discard();  // a refused resume leaves no lock file it made
    throw;
  }
}

std::unique_ptr<Run> Run::resume_locked(RunSetup setup, const std::function<void(Config&)>& edit) {
  const std::string dir = setup.dir;
  remove_stale_temporaries(dir);
  if (fs::is_directory(run_checkpoints_dir(dir)))
    remove_stale_temporaries(run_checkpoints_dir(dir));
  Config as_recorded;
  std::vector<std::string> changed;
  const Config config = resume_config(dir, edit, as_recorded, changed);
  const std::optional<RunRecord> record = read_run_record(dir);
  if (record && record->algo != name_of(config.train.algo))
    throw InputError("--resume " + dir + ": run.json's algorithm '" + record->algo +
                     "' differs from config.toml's train.algo '" + name_of(config.train.algo) +
                     "'");
  const uint64_t seed = record ? record->seed : 0;
  std::unique_ptr<Run> run(new Run(std::move(setup), config, seed));
  auto members = run->new_members();
  const bool exact = run->load_newest_checkpoint(members);
  run->members_ = Members(std::move(members), config.train.torch_threads);
  std::vector<EpisodeRow> keep;
  if (run->resumed_from_.empty()) {
    if (!record)
      throw InputError("--resume " + dir +
                       " has no intact checkpoint and no run.json to start over from; " +
                       "start it again with --out " + dir + " --force");
    run->say(dir + " has no intact checkpoint: starting the run over (seed " +
             std::to_string(seed) + ")");
  } else {
    const uint64_t trained_seed = run->trainer().seed();
    if (record && record->seed != trained_seed)
      throw InputError("--resume " + dir + ": run.json's seed " + std::to_string(record->seed) +
                       " differs from the seed " + std::to_string(trained_seed) + " that " +
                       member_dir(run->resumed_from_, 0, run->members_.size()) +
                       "/trainer.json records");
    run->seed_ = trained_seed;
    // Rows after the checkpoint are dropped: their training state is gone.
    const std::vector<EpisodeRow> rows = read_run_progress(dir);
    for (const EpisodeRow& r : rows)
      if (r.episode <= run->members_.total_episodes_trained()) keep.push_back(r);
    run->check_history(rows, keep);
  }
  run->refuse_shorter(as_recorded.train);
  run->episodes_ = run->members_.total_episodes_trained();
  // Only a run that trains on goes on differently (a complete one trains nothing).
  if (!exact && !run->done())
    run->say("resuming from " + run->resumed_from_ +
             " with a refilled replay memory (the checkpoint holds none): " +
             "the run goes on, but not exactly as it would have without the interruption");
  // Rewritten only when the resume changed a key (train.steps, say): a
  // resume that changes nothing leaves the file as it was.
  if (!changed.empty()) write_file_atomically(run_config_path(dir), to_toml(config));
  run->lag_changed_ = config.train.ensemble_lag != as_recorded.train.ensemble_lag;
  run->open_progress(keep);
  run->selection_ = Selection(dir, config, run->setup_.stop);
  run->selection_.load_recorded();
  if (record) {
    // The levels reached after the checkpoint resumed are reached again (or not).
    run->record_ = *record;
    run->has_record_ = true;
    auto& reached = run->record_.time_to_policy;
    const int64_t total = run->members_.total_interactions();
    const size_t before = reached.size();
    reached.erase(std::remove_if(reached.begin(), reached.end(),
                                 [&](const PolicyTime& p) { return p.interactions > total; }),
                  reached.end());
    if (reached.size() != before) write_run_record(dir, run->record_);
  }
  const TrainConfig& t = config.train;
  const int64_t n = run->trainer().interactions();
  run->next_checkpoint_ = (n / t.checkpoint_every + 1) * t.checkpoint_every;
  if (t.select_every > 0) run->next_select_ = (n / t.select_every + 1) * t.select_every;
  // A checkpoint exactly at a validation point may predate that validation
  // (members stopped there by a signal meet at it unvalidated; one member
  // checkpoints before it validates): it validates again first, which
  // changes nothing when it had (the same networks give the same verdict).
  run->validate_first_ = t.select_every > 0 && n > 0 && n % t.select_every == 0 && !run->done();
  run->last_checkpoint_ = run->resumed_from_.empty() ? -1 : n;
  return run;
}

bool Run::load_newest_checkpoint(std::vector<std::unique_ptr<Trainer>>& members) {
  const std::string& dir = setup_.dir;
  const auto candidates = list_checkpoints(dir);
  std::string first_error;
  bool exact = true;
  for (const CheckpointDir& cp : candidates) {
    try {
      exact = load_members(members, cp.path);
      resumed_from_ = cp.path;
      return exact;
    } catch (const ConfigContradiction&) {
      throw;
    } catch (const InputError& e) {
      if (first_error.empty()) first_error = e.what();
      say(std::string(e.what()) + "; trying the next older checkpoint");
      members.clear();          // (their memories go before the next ones are made)
      members = new_members();  // a failed load may have changed them
    }
  }
  if (candidates.empty()) return exact;
  const bool any_state = std::any_of(candidates.begin(), candidates.end(),
                                     [](const CheckpointDir& c) { return c.trainer_state; });
  if (!any_state)
    throw InputError("--resume " + dir +
                     ": its checkpoints hold models but no trainer state (no trainer.json), so "
                     "it cannot be continued; train a new run with --out, or start this one "
                     "over with --out " +
                     dir + " --force (which moves it to " + dir + ".replaced-<time> first)");
  throw InputError("--resume " + dir + ": none of its checkpoints loads (the newest: " +
                   first_error + "); start it over with --out " + dir +
                   " --force (which moves it to " + dir + ".replaced-<time> first)");
}

void Run::refuse_shorter(const TrainConfig& was) const {
  // A shorter length than what is already trained would leave config.toml
  // describing a run that is not the one on disk: refused, nothing written.
  const auto refuse = [&](const char* key, int64_t asked, int64_t done, const char* what) {
    throw InputError("--resume " + setup_.dir + ": " + key + " " + std::to_string(asked) +
                     " is fewer than the " + std::to_string(done) + " " + what +
                     " it has already trained; accepted: " + std::to_string(done) + " or more");
  };
  const TrainConfig& t = config_.train;
  const int64_t at = trainer().interactions();
  if (t.episodes == 0 && t.steps != was.steps && t.steps < at)
    refuse("train.steps", t.steps, at, "interactions");
  if (t.episodes > 0 && t.episodes != was.episodes && t.episodes < members_.most_episodes())
    refuse("train.episodes", t.episodes, members_.most_episodes(), "episodes");
}

void Run::check_history(const std::vector<EpisodeRow>& rows,
                        const std::vector<EpisodeRow>& keep) const {
  // At a checkpoint every member is at its count n and every row up to it
  // is on disk: progress.csv's rows with step <= n are exactly the episodes
  // its trainer.json records, and no row after them ends by n.
  const std::string state = member_dir(resumed_from_, 0, members_.size()) + "/trainer.json";
  const std::string csv = run_progress_path(setup_.dir);
  const int64_t n = trainer().interactions();
  const int64_t episodes = members_.total_episodes_trained();
  const std::string where = "--resume " + setup_.dir + ": ";
  if (int64_t(keep.size()) < episodes)
    throw InputError(where + csv + " holds " + std::to_string(keep.size()) +
                     " episodes, fewer than the " + std::to_string(episodes) + " " + state +
                     (members_.size() > 1 ? " and its other members record" : " records") +
                     " (episodes were lost); the history does not match the checkpoint");
  for (const EpisodeRow& r : keep)
    if (r.step > n)
      throw InputError(where + csv + "'s episode " + std::to_string(r.episode) + " ends at step " +
                       std::to_string(r.step) + ", after the " + std::to_string(n) +
                       " interactions " + state +
                       " records; the history does not match the checkpoint");
  if (rows.size() > keep.size() && rows[keep.size()].step <= n)
    throw InputError(where + csv + "'s episode " + std::to_string(rows[keep.size()].episode) +
                     " ends at step " + std::to_string(rows[keep.size()].step) + ", within the " +
                     std::to_string(n) + " interactions of the checkpoint, but " + state +
                     " records " + std::to_string(episodes) +
                     " episodes; the history does not match the checkpoint");
}

void Run::open_progress(const std::vector<EpisodeRow>& keep) {
  const std::string csv = run_progress_path(setup_.dir);
  std::string text = progress_header() + "\n";
  for (const EpisodeRow& r : keep) {
    text += progress_line(r) + "\n";
    last100_.push_back(r.success);
    if (last100_.size() > 100) last100_.erase(last100_.begin());
  }
  write_file_atomically(csv, text);
  progress_ = AppendFile(csv);
}

double Run::success100() const {
  if (last100_.empty()) return 0;
  double s = 0;
  for (int x : last100_) s += x;
  return s / double(last100_.size());
}

void Run::sync_members() {
  if (!members_.started()) return;  // never stepped: every member where it was loaded
  members_.sync();
  emit_rows();
}

void Run::emit_rows() {
  std::string lines;
  for (EpisodeRow& r : members_.take_rows()) {
    r.episode = ++episodes_;
    lines += progress_line(r) + "\n";
    last100_.push_back(r.success);
    if (last100_.size() > 100) last100_.erase(last100_.begin());
    recent_success100_.push_back(float(success100()));
    recent_.push_back(r);
  }
  if (!lines.empty()) progress_.append(lines);
}

void Run::step() {
  if (validate_first_) {  // a resume at a validation point that may have been skipped
    validate_first_ = false;
    validate_now();
  }
  recent_.clear();
  recent_success100_.clear();
  const TrainConfig& t = config_.train;
  // The next meeting point: a checkpoint, a validation, the end.
  int64_t meet = next_checkpoint_;
  if (t.select_every > 0) meet = std::min(meet, next_select_);
  // The other members run ahead of member 0 by at most 64 vector steps.
  members_.step(meet, 64 * int64_t(t.num_envs));
  emit_rows();
  const int64_t n = trainer().interactions();
  if (n >= next_checkpoint_) {
    checkpoint_named(next_checkpoint_);
    next_checkpoint_ += t.checkpoint_every;
  }
  if (t.select_every > 0 && n >= next_select_) {
    validate_now();
    next_select_ += t.select_every;
  }
}

bool Run::advance() {
  const bool stopping = setup_.stop && setup_.stop->load();
  if (!done() && !stopping) {
    step();
    return true;
  }
  finish(stopping);
  return false;
}

bool Run::train(const std::function<void(const Run&)>& after_step) {
  while (advance())
    if (after_step && !recent_.empty()) after_step(*this);
  return !interrupted_;
}

void Run::checkpoint_named(int64_t n) {
  sync_members();
  progress_.sync();
  save_checkpoint_to(run_checkpoint_dir(setup_.dir, n));
  last_checkpoint_ = trainer().interactions();
}

void Run::checkpoint() {
  sync_members();  // a member ahead of member 0 brings the others to its count
  if (last_checkpoint_ == trainer().interactions()) return;
  checkpoint_named(trainer().interactions());
}

void Run::save_checkpoint_to(const std::string& target, bool final_model) {
  std::function<void(const std::string&, int)> adjust;
  if (final_model && config_.train.ensemble_lag > 0)
    adjust = [this](const std::string& staged, int k) {
      add_lagged_snapshot(setup_.dir, staged, config_.train.ensemble_lag,
                          members_[size_t(k)].interactions(), k, members(), setup_.say);
    };
  write_checkpoint(members_.trainers(), setup_.dir, target, adjust);
}

void Run::validate_now() {
  selection_.validate(
      model_copy(), trainer().interactions(), [this](const std::string& d) { save_model_to(d); },
      setup_.say);
  record_time_to_policy();
}

void Run::hold_clock(bool held) {
  if (held == clock_held_) return;
  clock_held_ = held;
  // The members running ahead on their threads stop at their next vector
  // step first, so that none trains on a held clock (their clocks stay member 1's).
  if (held) members_.interrupt_chunks();
  for (size_t k = 0; k < members_.size(); ++k) members_[k].hold_clock(held);
}

void Run::record_time_to_policy() {
  if (!has_record_ || selection_.last_validated() != trainer().interactions()) return;
  auto& reached = record_.time_to_policy;
  bool added = false;
  for (double level : kPolicyLevels) {
    const bool known = std::any_of(reached.begin(), reached.end(),
                                   [&](const PolicyTime& p) { return p.level == level; });
    if (known || selection_.last_rate() < level) continue;
    PolicyTime p;
    p.level = level;
    p.interactions = trainer().interactions() * int64_t(members_.size());  // they meet here
    p.seconds = trainer().seconds();
    p.validation = selection_.last_rate();
    reached.push_back(p);
    added = true;
    char buf[160];
    std::snprintf(buf, sizeof buf,
                  "time to policy: validation reached %.2f after %.2f M interactions%s, %.0f s",
                  level, double(p.interactions) / 1e6, members_.size() > 1 ? " (all members)" : "",
                  p.seconds);
    say(buf);
  }
  if (added) write_run_record(setup_.dir, record_);
}

bool train_run(const Config& config, uint64_t seed, RunSetup setup,
               const std::function<void(const Run&)>& progress) {
  std::unique_ptr<Run> run;
  if (is_run_dir(setup.dir) && !list_checkpoints(setup.dir).empty()) {
    run = Run::resume(setup, [&](Config& c) {
      c.train.steps = config.train.steps;
      c.train.episodes = config.train.episodes;
    });
    if (progress)
      progress(*run);  // where it stands before any step (all of it, for a complete run)
    if (run->done() && !run->final_outdated()) return true;  // complete
  } else {
    setup.force = true;  // a run killed before its first checkpoint starts over
    run = Run::create(config, seed, setup);
  }
  return run->train(progress);
}

bool Run::final_outdated() const {
  if (!done() || resumed_from_.empty()) return false;
  return lag_changed_ || resumed_from_ != run_final_dir(setup_.dir);
}

void Run::rewrite_final() { save_checkpoint_to(run_final_dir(setup_.dir), /*final_model=*/true); }

void Run::finish(bool interrupted) {
  interrupted_ = interrupted;
  sync_members();
  progress_.sync();
  if (interrupted) checkpoint();
  save_checkpoint_to(run_final_dir(setup_.dir), /*final_model=*/true);
  const bool stopping = setup_.stop && setup_.stop->load();
  if (config_.train.select_every > 0 && !interrupted && !stopping &&
      trainer().interactions() != selection_.last_validated())
    validate_now();
}

}  // namespace rodcarry
