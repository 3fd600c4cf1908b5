#include "core/learn/run.h"

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>

#include "core/learn/model_policy.h"
#include "core/sim/evaluator.h"
#include "core/sim/rng.h"

namespace rodcarry {

namespace fs = std::filesystem;

namespace {

constexpr int64_t kMaxSmallJson = 1 << 20;

bool path_exists(const fs::path& p) {
  std::error_code ec;
  return fs::exists(p, ec);
}

// Where member k's trainer state is in checkpoint `cp` of a run of `members`
// members: at its top for one member, in member<k+1>/ for more.
fs::path member_dir(const fs::path& cp, size_t k, size_t members) {
  return members == 1 ? cp : cp / ("member" + std::to_string(k + 1));
}

// The interactions a checkpoint directory records (its first member's; -1
// when unreadable).
int64_t checkpoint_interactions(const fs::path& dir) {
  for (const fs::path& state : {dir / "trainer.json", dir / "member1" / "trainer.json"}) {
    if (!path_exists(state)) continue;
    try {
      const auto j =
          nlohmann::json::parse(read_file(state.string(), kMaxSmallJson, "trainer state"));
      const auto& n = j.at("interactions");  // a float would convert, undefined past int64
      return n.is_number_integer() ? n.get<int64_t>() : -1;
    } catch (const std::exception&) {
      return -1;
    }
  }
  return -1;
}

// Every member from checkpoint `cp`; true when every load is exact. Throws
// what Trainer::load_checkpoint throws (the members are then partly loaded).
bool load_members(std::vector<std::unique_ptr<Trainer>>& members, const fs::path& cp) {
  bool exact = true;
  for (size_t k = 0; k < members.size(); ++k)
    exact = members[k]->load_checkpoint(member_dir(cp, k, members.size()).string()) && exact;
  return exact;
}

// The ensemble of models, as a run of several members makes its model: the
// members' interaction count (every member's) and their episodes together.
LoadedModel members_ensemble(std::vector<LoadedModel> parts) {
  int64_t episodes = 0;
  std::vector<std::string> names;
  for (const LoadedModel& m : parts) {
    episodes += m.meta.episodes;
    names.push_back("member " + std::to_string(names.size() + 1));
  }
  LoadedModel e = ensemble_of(std::move(parts), names);
  e.meta.episodes = episodes;
  return e;
}

// Every checkpoint of a run, newest first: checkpoints/step_<N>/ and final/.
// One whose trainer.json cannot be read is ordered by its name's N.
std::vector<fs::path> checkpoints_newest_first(const fs::path& run) {
  std::vector<std::pair<int64_t, fs::path>> found;
  std::error_code ec;
  for (fs::directory_iterator it(run / "checkpoints", ec), end; !ec && it != end;
       it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name.rfind("step_", 0) != 0 || name.find(".tmp.") != std::string::npos) continue;
    int64_t n = checkpoint_interactions(it->path());
    if (n < 0) n = std::atoll(name.c_str() + 5);
    found.push_back({n, it->path()});
  }
  if (path_exists(run / "final" / "trainer.json") ||
      path_exists(run / "final" / "member1" / "trainer.json"))
    found.push_back({checkpoint_interactions(run / "final"), run / "final"});
  // Newest first; at equal counts final/ (written last) before its step_<N>.
  std::stable_sort(found.begin(), found.end(), [](const auto& a, const auto& b) {
    if (a.first != b.first) return a.first > b.first;
    return a.second.filename() == "final" && b.second.filename() != "final";
  });
  std::vector<fs::path> out;
  for (auto& f : found) out.push_back(f.second);
  return out;
}

bool holds_run(const fs::path& dir) {
  return path_exists(dir / "progress.csv") || path_exists(dir / "config.toml");
}

}  // namespace

std::string default_run_dir(const std::string& root, const std::string& prefix, Algo algo,
                            uint64_t seed) {
  char stamp[32];
  const std::time_t now = std::time(nullptr);
  std::strftime(stamp, sizeof stamp, "%Y%m%d-%H%M%S", std::localtime(&now));
  std::string base = prefix + name_of(algo) + "__";
  if (prefix.empty()) base += std::to_string(seed) + "__";
  base += stamp;
  std::string dir = (fs::path(root) / base).string();
  for (int k = 2; path_exists(dir); ++k)
    dir = (fs::path(root) / (base + "-" + std::to_string(k))).string();
  return dir;
}

uint64_t member_seed(uint64_t seed, int k) {
  return k == 0 ? seed : Rng(seed, 0x6d656d62ULL + uint64_t(k)).next();
}

Run::Run(RunSetup setup, Config config, uint64_t seed)
    : setup_(std::move(setup)), config_(std::move(config)), seed_(seed) {}

Run::~Run() {
  // A chunk still running (an error ended the run) finishes before the
  // members and its rows go; what it threw is dropped with the run.
  try {
    quiesce();
  } catch (...) {
  }
}

void Run::say(const std::string& text) const {
  if (setup_.say) setup_.say(text);
}

namespace {
std::vector<std::unique_ptr<Trainer>> make_members(const Config& config, uint64_t seed) {
  std::vector<std::unique_ptr<Trainer>> m;
  for (int k = 0; k < member_count(config.train); ++k)
    m.push_back(std::make_unique<Trainer>(config, member_seed(seed, k)));
  return m;
}
}  // namespace

std::vector<std::unique_ptr<Trainer>> Run::new_members() const {
  return make_members(config_, seed_);
}

std::optional<uint64_t> recorded_run_seed(const std::string& dir) {
  try {
    const auto j = nlohmann::json::parse(
        read_file((fs::path(dir) / "run.json").string(), kMaxSmallJson, "run"));
    const auto& seed = j.at("seed");
    // A fraction, a negative or a number past 2^64 is no seed (and converting
    // such a float to an integer is undefined).
    if (!seed.is_number_unsigned()) return std::nullopt;
    return seed.get<uint64_t>();
  } catch (const std::exception&) {
    return std::nullopt;
  }
}

bool Run::done() const {
  for (const auto& m : members_)
    if (!m->done()) return false;
  return true;
}

int64_t Run::total_interactions() const {
  int64_t n = 0;
  for (const auto& m : members_) n += m->interactions();
  return n;
}

int64_t Run::total_episodes() const { return episodes_; }

LoadedModel Run::model_copy() {
  if (members_.size() == 1) return members_[0]->model_copy();
  quiesce();  // no member's networks change while they are copied
  std::vector<LoadedModel> parts;
  for (auto& m : members_) parts.push_back(m->model_copy());
  return members_ensemble(std::move(parts));
}

void Run::save_model_to(const std::string& dir) {
  if (members_.size() == 1) return members_[0]->save(dir);
  LoadedModel m = model_copy();
  save_model(dir, m.meta, m.nets);
}

std::unique_ptr<Run> Run::create(const Config& asked, uint64_t seed, RunSetup setup) {
  const Config config = resolved(asked);  // its config.toml names the learner's own values
  const fs::path dir(setup.dir);
  std::error_code ec;
  const auto st = fs::status(dir, ec);
  if (ec && ec != std::errc::no_such_file_or_directory)
    throw InputError("--out " + setup.dir + ": " + ec.message());
  if (fs::exists(st) && !fs::is_directory(st))
    throw InputError("--out " + setup.dir + " is a file, not a directory");
  fs::create_directories(dir, ec);
  if (ec || ::access(dir.c_str(), W_OK) != 0)
    throw InputError("--out " + setup.dir + " is not writable");
  std::unique_ptr<Run> run(new Run(std::move(setup), config, seed));
  run->lock_ = DirLock(run->setup_.dir);  // a second trainer on this directory stops here
  if (holds_run(dir)) {
    // --force takes over a run none of whose checkpoints loads (killed
    // before its first, or damaged); one that can be continued is kept.
    // The probe loads it as a resume would: with its own config.toml and seed
    // (today's defaults may differ from what it was trained with).
    bool intact = false;
    if (run->setup_.force) {
      Config recorded = config;
      try {
        recorded = load_run_config((dir / "config.toml").string());
      } catch (const std::exception&) {
      }
      const uint64_t recorded_seed = recorded_run_seed(dir.string()).value_or(seed);
      for (const fs::path& cp : checkpoints_newest_first(dir)) {
        try {
          auto probe = make_members(recorded, recorded_seed);
          load_members(probe, cp);
          intact = true;
          break;
        } catch (const ConfigContradiction&) {
          intact = true;  // it loads, but not with its config.toml: --resume says why
          break;
        } catch (const InputError&) {
        }
      }
    }
    if (!run->setup_.force || intact)
      throw InputError("--out " + run->setup_.dir +
                       " already holds a run (continue it with --resume" +
                       std::string(intact ? ": it has an intact checkpoint"
                                          : ", or start it over with --force") +
                       ")");
    run->say(run->setup_.dir +
             " holds a run with no checkpoint that loads: starting it over (--force)");
    for (const char* part : {"checkpoints", "final", "best"}) fs::remove_all(dir / part, ec);
  }
  remove_stale_temporaries(run->setup_.dir);
  write_file_atomically((dir / "config.toml").string(), to_toml(config));
  nlohmann::ordered_json j;
  j["seed"] = seed;
  j["algo"] = name_of(config.train.algo);
  j["format"] = 1;
  if (config.train.members > 1) {
    j["members"] = config.train.members;
    std::vector<uint64_t> seeds;
    for (int k = 0; k < config.train.members; ++k) seeds.push_back(member_seed(seed, k));
    j["member_seeds"] = seeds;
  }
  write_file_atomically((dir / "run.json").string(), j.dump(2) + "\n");
  run->members_ = run->new_members();
  run->open_progress({});
  run->next_checkpoint_ = config.train.checkpoint_every;
  run->next_select_ = config.train.select_every;
  return run;
}

std::unique_ptr<Run> Run::resume(RunSetup setup, const std::function<void(Config&)>& edit) {
  const fs::path dir(setup.dir);
  std::error_code ec;
  if (!fs::is_regular_file(dir / "config.toml", ec) || !path_exists(dir / "progress.csv"))
    throw InputError("--resume " + setup.dir +
                     " is not a run directory (no config.toml and progress.csv)");
  DirLock lock(setup.dir);
  remove_stale_temporaries(setup.dir);
  if (fs::is_directory(dir / "checkpoints", ec))
    remove_stale_temporaries((dir / "checkpoints").string());
  Config config = load_run_config((dir / "config.toml").string());
  const Config as_recorded = config;
  if (edit) edit(config);
  config = resolved(config);
  // A key given now (--set) that a resume may not change is refused here, by
  // name: the checkpoint's networks were trained with the recorded value.
  const std::vector<std::string> changed = config_differences(config, as_recorded);
  for (const std::string& d : changed)
    if (!resume_may_change(d.substr(0, d.find(' '))))
      throw InputError("--resume " + setup.dir + " cannot change " + d +
                       ": a resume may change only " + resumable_keys() +
                       "; train a new run (--out) for the other value");
  validate(config);
  const std::optional<uint64_t> recorded_seed = recorded_run_seed(dir.string());
  const bool have_seed = recorded_seed.has_value();
  const uint64_t seed = recorded_seed.value_or(0);
  std::unique_ptr<Run> run(new Run(std::move(setup), config, seed));
  run->lock_ = std::move(lock);
  auto members = run->new_members();
  const auto candidates = checkpoints_newest_first(dir);
  std::string first_error;
  bool exact = true;
  for (const fs::path& cp : candidates) {
    try {
      exact = load_members(members, cp);
      run->resumed_from_ = cp.string();
      break;
    } catch (const ConfigContradiction&) {
      throw;
    } catch (const InputError& e) {
      if (first_error.empty()) first_error = e.what();
      run->say(std::string(e.what()) + "; trying the next older checkpoint");
      members.clear();               // (their memories go before the next ones are made)
      members = run->new_members();  // a failed load may have changed them
    }
  }
  int64_t trained_episodes = 0, most_episodes = 0;  // all members', and the most one member has
  for (const auto& m : members) {
    trained_episodes += m->episodes();
    most_episodes = std::max(most_episodes, m->episodes());
  }
  Trainer* trainer = members[0].get();
  std::vector<EpisodeRow> keep;
  if (run->resumed_from_.empty() && !candidates.empty())
    throw InputError("--resume " + run->setup_.dir +
                     ": none of its checkpoints loads (the newest: " + first_error +
                     "); start it over with --out " + run->setup_.dir + " --force");
  if (run->resumed_from_.empty()) {
    if (!have_seed)
      throw InputError("--resume " + run->setup_.dir +
                       " has no intact checkpoint and no run.json to start over from; " +
                       "start it again with --out " + run->setup_.dir + " --force");
    run->say(run->setup_.dir + " has no intact checkpoint: starting the run over (seed " +
             std::to_string(seed) + ")");
  } else {
    run->seed_ = trainer->seed();
    // Rows after the checkpoint are dropped: their training state is gone.
    for (const EpisodeRow& r : read_progress((dir / "progress.csv").string(), trained_episodes))
      if (r.episode <= trained_episodes) keep.push_back(r);
  }
  // A shorter length than what is already trained would leave config.toml
  // describing a run that is not the one on disk: refused, nothing written.
  const TrainConfig& was = as_recorded.train;
  const auto refuse_shorter = [&](const char* key, int64_t asked, int64_t done, const char* what) {
    throw InputError("--resume " + run->setup_.dir + ": " + key + " " + std::to_string(asked) +
                     " is fewer than the " + std::to_string(done) + " " + what +
                     " it has already trained; accepted: " + std::to_string(done) + " or more");
  };
  if (config.train.episodes == 0 && config.train.steps != was.steps &&
      config.train.steps < trainer->interactions())
    refuse_shorter("train.steps", config.train.steps, trainer->interactions(), "interactions");
  if (config.train.episodes > 0 && config.train.episodes != was.episodes &&
      config.train.episodes < most_episodes)
    refuse_shorter("train.episodes", config.train.episodes, most_episodes, "episodes");
  run->members_ = std::move(members);
  run->episodes_ = trained_episodes;
  // Only a run that trains on goes on differently (a complete one trains nothing).
  if (!exact && !run->done())
    run->say("resuming from " + run->resumed_from_ +
             " with a refilled replay memory (the checkpoint holds none): " +
             "the run goes on, but not exactly as it would have without the interruption");
  // Rewritten only when the resume changed a key (train.steps, say): a
  // resume that changes nothing leaves the file as it was.
  if (!changed.empty()) write_file_atomically((dir / "config.toml").string(), to_toml(config));
  run->lag_changed_ = config.train.ensemble_lag != as_recorded.train.ensemble_lag;
  run->open_progress(keep);
  const TrainConfig& t = config.train;
  try {
    const auto j = nlohmann::json::parse(
        read_file((dir / "best" / "selection.json").string(), kMaxSmallJson, "selection"));
    run->best_rate_ = j.at("success_rate").get<double>();
    run->best_at_ = j.at("interactions").get<int64_t>();
  } catch (const std::exception&) {
  }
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

void Run::start_chunk(size_t k, int64_t target) {
  Trainer& m = *members_[k];
  if (busy_[k] || m.done() || m.interactions() >= target) return;
  while (workers_.size() + 1 < members_.size())
    workers_.push_back(std::make_unique<Worker>(config_.train.torch_threads));
  busy_[k] = 1;
  std::vector<EpisodeRow>& out = chunk_rows_[k];
  workers_[k - 1]->run([&m, &out, target] {
    while (!m.done() && m.interactions() < target) {
      m.step();
      out.insert(out.end(), m.recent().begin(), m.recent().end());
    }
  });
}

void Run::collect(size_t k, bool block) {
  if (!busy_[k] || (!block && !workers_[k - 1]->finished())) return;
  busy_[k] = 0;
  try {
    workers_[k - 1]->wait();
  } catch (...) {  // TrainingDiverged, IoError: thrown by the next step() or meeting
    if (!chunk_error_) chunk_error_ = std::current_exception();
  }
  reached_[k] = members_[k]->interactions();
  queued_[k].insert(queued_[k].end(), chunk_rows_[k].begin(), chunk_rows_[k].end());
  chunk_rows_[k].clear();
}

void Run::rethrow_chunk_error() {
  if (!chunk_error_) return;
  auto e = chunk_error_;
  chunk_error_ = nullptr;
  std::rethrow_exception(e);
}

void Run::quiesce() {
  for (size_t k = 1; k < busy_.size(); ++k) collect(k, true);
}

void Run::bring_members_to(int64_t n) {
  rethrow_chunk_error();
  for (size_t k = 1; k < members_.size(); ++k) {
    collect(k, true);
    rethrow_chunk_error();
    start_chunk(k, n);
  }
  Trainer& first = *members_[0];
  while (!first.done() && first.interactions() < n) {
    first.step();
    queued_[0].insert(queued_[0].end(), first.recent().begin(), first.recent().end());
  }
  reached_[0] = first.interactions();
  quiesce();
  rethrow_chunk_error();
}

void Run::sync_members() {
  if (busy_.size() != members_.size()) return;  // never stepped: every member where it was loaded
  for (size_t k = 1; k < members_.size(); ++k) collect(k, true);
  int64_t n = 0;
  for (const auto& m : members_) n = std::max(n, m->interactions());
  bring_members_to(n);
  emit_rows();
}

void Run::emit_rows() {
  // Rows of the steps every member has made (a member that is done has made
  // all of its own), ordered as lockstep would write them: by step, and
  // within a step member 1's, then member 2's.
  int64_t upto = INT64_MAX;
  for (size_t k = 0; k < members_.size(); ++k)
    if (busy_[k] || !members_[k]->done()) upto = std::min(upto, reached_[k]);
  std::vector<EpisodeRow> out;
  for (auto& q : queued_) {
    auto cut =
        std::find_if(q.begin(), q.end(), [upto](const EpisodeRow& r) { return r.step > upto; });
    out.insert(out.end(), q.begin(), cut);
    q.erase(q.begin(), cut);
  }
  std::stable_sort(out.begin(), out.end(),
                   [](const EpisodeRow& a, const EpisodeRow& b) { return a.step < b.step; });
  std::string lines;
  for (EpisodeRow& r : out) {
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
  const size_t members = members_.size();
  if (busy_.size() != members) {
    busy_.assign(members, 0);
    chunk_rows_.assign(members, {});
    queued_.assign(members, {});
    reached_.clear();
    for (const auto& m : members_) reached_.push_back(m->interactions());
  }
  recent_.clear();
  recent_success100_.clear();
  const TrainConfig& t = config_.train;
  Trainer& first = *members_[0];
  // The next meeting point: a checkpoint, a validation, the end.
  int64_t meet = next_checkpoint_;
  if (t.select_every > 0) meet = std::min(meet, next_select_);
  // The other members run ahead of member 0 by at most 64 vector steps, so
  // that a pause (the app) holds them too, and none passes the meeting point.
  const int64_t lead = 64 * int64_t(t.num_envs);
  if (!first.done()) {
    for (size_t k = 1; k < members; ++k) {
      collect(k, false);
      start_chunk(k, std::min(meet, first.interactions() + lead));
    }
    first.step();
    queued_[0].insert(queued_[0].end(), first.recent().begin(), first.recent().end());
    reached_[0] = first.interactions();
    for (size_t k = 1; k < members; ++k) collect(k, false);
  }
  rethrow_chunk_error();
  const int64_t n = first.interactions();
  // At a meeting point, or the end (train.members > 1 trains train.steps,
  // the same count for every member: validate()), every member is at n.
  if (members > 1 && (n >= meet || first.done())) bring_members_to(n);
  emit_rows();
  if (n >= next_checkpoint_) {
    checkpoint_named(next_checkpoint_);
    next_checkpoint_ += t.checkpoint_every;
  }
  if (t.select_every > 0 && n >= next_select_) {
    validate_now();
    next_select_ += t.select_every;
  }
}

void Run::checkpoint_named(int64_t n) {
  sync_members();
  progress_.sync();
  save_checkpoint_to(
      (fs::path(setup_.dir) / "checkpoints" / ("step_" + std::to_string(n))).string());
  last_checkpoint_ = trainer().interactions();
}

void Run::checkpoint() {
  sync_members();  // a member ahead of member 0 brings the others to its count
  if (last_checkpoint_ == trainer().interactions()) return;
  checkpoint_named(trainer().interactions());
}

void Run::save_checkpoint_to(const std::string& target, bool final_model) {
  std::error_code ec;
  fs::create_directories(fs::path(target).parent_path(), ec);
  const std::string staged = target + ".tmp." + std::to_string(::getpid());
  fs::remove_all(staged, ec);
  const size_t members = members_.size();
  try {
    std::vector<LoadedModel> parts;
    for (size_t k = 0; k < members; ++k) {
      const std::string at = member_dir(staged, k, members).string();
      members_[k]->save_checkpoint(at);
      if (final_model && config_.train.ensemble_lag > 0) add_ensemble_member(at, int(k));
      if (members > 1) parts.push_back(load_model(at));
    }
    if (members > 1) {  // the checkpoint's model: the members' ensemble
      LoadedModel e = members_ensemble(std::move(parts));
      save_model(staged, e.meta, e.nets);
    }
    replace_directory(staged, target);
  } catch (...) {
    fs::remove_all(staged, ec);
    throw;
  }
  // Only the newest checkpoint keeps the replay memory (it is large): an
  // older one still resumes, with a refilled memory.
  for (const fs::path& cp : checkpoints_newest_first(setup_.dir))
    if (cp != fs::path(target))
      for (size_t k = 0; k < members; ++k)
        for (int l = 0; l < 2; ++l)
          fs::remove(member_dir(cp, k, members) / ("memory" + std::to_string(l) + ".bin"), ec);
}

void Run::add_ensemble_member(const std::string& staged, int k) {
  const int64_t lag = config_.train.ensemble_lag;
  const int64_t want = members_[size_t(k)]->interactions() - lag;
  const std::string who = members_.size() > 1 ? "member " + std::to_string(k + 1) + ": " : "";
  const std::string why = who + "train.ensemble_lag " + std::to_string(lag) + ": ";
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
      const std::string older = member_dir(cp, size_t(k), members_.size()).string();
      parts.push_back(load_model(older));
      LoadedModel e = ensemble_of(std::move(parts), {"final/", older});
      e.meta.trainings = 1;  // two snapshots of one training
      save_model(staged, e.meta, e.nets);
      say((who.empty() ? "final/ is" : who + "its part of final/ is") +
          " the ensemble of the final network and the one of " + older + " (" + std::to_string(n) +
          " interactions)");
      return;
    } catch (const InputError& err) {
      say(why + std::string(err.what()) + "; trying the next older checkpoint");
    }
  }
  const std::string alone = who.empty() ? "so final/ is the final network alone"
                                        : "so its part of final/ is its final network alone";
  if (any_old_enough)
    say(why + "none of the checkpoints that much older loads, " + alone);
  else
    say(why + "no checkpoint is that much older than the final network (" +
        std::to_string(members_[size_t(k)]->interactions()) + " interactions), " + alone);
}

void Run::validate_now() {
  const TrainConfig& t = config_.train;
  ModelPolicy policy(model_copy(), config_.task);
  EvalOptions opt;
  opt.trials = t.select_trials;
  opt.seed = uint64_t(t.select_seed);
  opt.distribution = t.starts;
  opt.stop = setup_.stop;
  const EvalResult r = evaluate(config_.task, policy, opt);
  if (r.stopped) return;  // a signal: no verdict from a partial validation
  last_validated_ = trainer().interactions();
  const bool better = r.success_rate > best_rate_;
  if (better) {
    best_rate_ = r.success_rate;
    best_at_ = trainer().interactions();
    const std::string target = (fs::path(setup_.dir) / "best").string();
    const std::string staged = target + ".tmp." + std::to_string(::getpid());
    std::error_code ec;
    fs::remove_all(staged, ec);
    try {
      save_model_to(staged);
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
  std::snprintf(buf, sizeof buf,
                "validation at step %lld: greedy success %.3f on %d %s starts (seed %lld)%s",
                (long long)trainer().interactions(), r.success_rate, t.select_trials,
                name_of(t.starts), (long long)t.select_seed, better ? ", best so far" : "");
  say(buf);
}

bool train_run(const Config& config, uint64_t seed, RunSetup setup,
               const std::function<void(const Run&)>& progress) {
  const fs::path dir(setup.dir);
  std::unique_ptr<Run> run;
  if (holds_run(dir) && !checkpoints_newest_first(dir).empty()) {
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
  sync_members();
  progress_.sync();
  if (interrupted) checkpoint();
  save_checkpoint_to((fs::path(setup_.dir) / "final").string(), /*final_model=*/true);
  const TrainConfig& t = config_.train;
  const bool stopping = setup_.stop && setup_.stop->load();
  if (t.select_every > 0 && !interrupted && !stopping &&
      trainer().interactions() != last_validated_)
    validate_now();
}

}  // namespace rodcarry
