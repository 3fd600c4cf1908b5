#include "core/sim/run_dir.h"

#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "core/sim/error.h"
#include "core/sim/files.h"

namespace rodcarry {

namespace fs = std::filesystem;

namespace {

constexpr int64_t kMaxSmallJson = 1 << 20;

bool path_exists(const fs::path& p) {
  std::error_code ec;
  return fs::exists(p, ec);
}

bool regular_file(const fs::path& p) {
  std::error_code ec;
  return fs::is_regular_file(p, ec);
}

bool is_temporary(const std::string& name) { return name.find(".tmp.") != std::string::npos; }

// The N of "step_<N>", or -1 for another name.
int64_t step_number(const std::string& name) {
  if (name.rfind("step_", 0) != 0 || is_temporary(name) || name.size() == 5) return -1;
  for (size_t i = 5; i < name.size(); ++i)
    if (name[i] < '0' || name[i] > '9') return -1;
  return std::atoll(name.c_str() + 5);
}

bool has_trainer_state(const fs::path& cp) {
  return path_exists(cp / "trainer.json") || path_exists(cp / "member1" / "trainer.json");
}

std::string stamp_now() {
  char stamp[32];
  const std::time_t now = std::time(nullptr);
  std::strftime(stamp, sizeof stamp, "%Y%m%d-%H%M%S", std::localtime(&now));
  return stamp;
}

}  // namespace

std::string run_json_path(const std::string& dir) { return (fs::path(dir) / "run.json").string(); }
std::string run_config_path(const std::string& dir) {
  return (fs::path(dir) / "config.toml").string();
}
std::string run_progress_path(const std::string& dir) {
  return (fs::path(dir) / "progress.csv").string();
}
std::string run_checkpoints_dir(const std::string& dir) {
  return (fs::path(dir) / "checkpoints").string();
}
std::string run_checkpoint_dir(const std::string& dir, int64_t interactions) {
  return (fs::path(dir) / "checkpoints" / ("step_" + std::to_string(interactions))).string();
}
std::string run_final_dir(const std::string& dir) { return (fs::path(dir) / "final").string(); }
std::string run_best_dir(const std::string& dir) { return (fs::path(dir) / "best").string(); }
std::string run_selection_path(const std::string& dir) {
  return (fs::path(dir) / "best" / "selection.json").string();
}

std::string member_dir(const std::string& cp, size_t k, size_t members) {
  return members == 1 ? cp : (fs::path(cp) / ("member" + std::to_string(k + 1))).string();
}

void write_run_record(const std::string& dir, const RunRecord& r) {
  nlohmann::ordered_json j;
  j["seed"] = r.seed;
  j["algo"] = r.algo;
  j["format"] = r.format;
  if (r.members > 1) {
    j["members"] = r.members;
    j["member_seeds"] = r.member_seeds;
  }
  if (!r.time_to_policy.empty()) {
    nlohmann::ordered_json levels = nlohmann::ordered_json::array();
    for (const PolicyTime& p : r.time_to_policy)
      levels.push_back({{"level", p.level},
                        {"interactions", p.interactions},
                        {"seconds", p.seconds},
                        {"validation", p.validation}});
    j["time_to_policy"] = levels;
  }
  write_file_atomically(run_json_path(dir), j.dump(2) + "\n");
}

std::optional<RunRecord> read_run_record(const std::string& dir) {
  const std::string path = run_json_path(dir);
  if (!path_exists(path)) return std::nullopt;
  RunRecord r;
  try {
    const auto j = nlohmann::json::parse(read_file(path, kMaxSmallJson, "run record"));
    // Integers in range only: a float (or an integer past int) converted to
    // an int is undefined behaviour (found by fuzzing).
    auto small_int = [&](const char* key, int fallback) {
      if (!j.contains(key)) return fallback;
      const auto& v = j.at(key);
      if (!v.is_number_integer() || v.get<int64_t>() < 0 || v.get<int64_t>() > 1000000)
        throw std::runtime_error(key);
      return int(v.get<int64_t>());
    };
    r.format = small_int("format", kRunFormat);  // (absent in runs written before the marker)
    // A fraction, a negative or a number past 2^64 is no seed (and converting
    // such a float to an integer is undefined; found by fuzzing).
    if (!j.at("seed").is_number_unsigned()) throw std::runtime_error("seed");
    r.seed = j.at("seed").get<uint64_t>();
    r.algo = j.at("algo").get<std::string>();
    r.members = small_int("members", 1);
    if (j.contains("member_seeds"))
      for (const auto& v : j.at("member_seeds")) {
        if (!v.is_number_unsigned()) throw std::runtime_error("member_seeds");
        r.member_seeds.push_back(v.get<uint64_t>());
      }
    if (j.contains("time_to_policy"))
      for (const auto& p : j.at("time_to_policy")) {
        // Numbers in range only: a float past 2^63 converted to an integer is undefined.
        const auto& n = p.at("interactions");
        if (!n.is_number_unsigned() || n.get<uint64_t>() > (uint64_t(1) << 62))
          throw std::runtime_error("interactions");
        PolicyTime t;
        t.level = p.at("level").get<double>();
        t.interactions = int64_t(n.get<uint64_t>());
        t.seconds = p.at("seconds").get<double>();
        t.validation = p.at("validation").get<double>();
        if (!(t.level >= 0 && t.level <= 1 && t.validation >= 0 && t.validation <= 1 &&
              t.seconds >= 0 && t.seconds < 1e12))
          throw std::runtime_error("time_to_policy");
        r.time_to_policy.push_back(t);
      }
  } catch (const InputError&) {
    throw;
  } catch (const std::exception&) {
    throw InputError("run record " + path +
                     " is not rodcarry's (it lacks \"seed\" or \"algo\", or is malformed)");
  }
  if (r.format != kRunFormat)
    throw InputError("run record " + path + " is of format " + std::to_string(r.format) +
                     "; this build reads format " + std::to_string(kRunFormat));
  return r;
}

DirKind dir_kind(const std::string& dir) {
  std::error_code ec;
  const auto st = fs::status(dir, ec);
  if (!fs::exists(st)) return DirKind::Missing;
  if (!fs::is_directory(st)) return DirKind::Other;
  const fs::path d(dir);
  if (path_exists(d / "run.json")) {
    try {
      if (read_run_record(dir)) return DirKind::Run;
    } catch (const InputError&) {
    }
  }
  if (regular_file(d / "config.toml") && regular_file(d / "progress.csv")) return DirKind::Run;
  // What rodcarry itself leaves in a directory it did not make a run of: a
  // lock file, temporaries of killed writers.
  for (fs::directory_iterator it(d, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name != "lock" && !is_temporary(name)) return DirKind::Other;
  }
  return ec ? DirKind::Other : DirKind::Empty;
}

bool is_run_dir(const std::string& dir) { return dir_kind(dir) == DirKind::Run; }

void make_out_dir(const std::string& flag, const std::string& dir) {
  std::error_code ec;
  const auto st = fs::status(dir, ec);
  if (ec && ec != std::errc::no_such_file_or_directory)
    throw InputError(flag + " " + dir + ": " + ec.message());
  if (fs::exists(st) && !fs::is_directory(st))
    throw InputError(flag + " " + dir + " is a file, not a directory");
  const fs::path full = fs::weakly_canonical(fs::absolute(dir, ec), ec);
  if (!ec && full == full.root_path())
    throw InputError(flag + " " + dir +
                     " is the file system's root; accepted: a new or empty directory");
  fs::create_directories(dir, ec);
  if (ec || ::access(dir.c_str(), W_OK) != 0)
    throw InputError(flag + " " + dir + " is not writable");
}

std::string move_run_aside(const std::string& dir) {
  std::string base = fs::path(dir).lexically_normal().string();
  while (base.size() > 1 && base.back() == '/') base.pop_back();
  base += ".replaced-" + stamp_now();
  std::string target = base;
  for (int k = 2; path_exists(target); ++k) target = base + "-" + std::to_string(k);
  if (::rename(dir.c_str(), target.c_str()) != 0)
    throw IoError("cannot move " + dir + " aside to " + target + ": " + std::strerror(errno));
  return target;
}

int64_t checkpoint_interactions(const std::string& cp) {
  for (const fs::path& state :
       {fs::path(cp) / "trainer.json", fs::path(cp) / "member1" / "trainer.json"}) {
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

std::vector<CheckpointDir> list_checkpoints(const std::string& dir) {
  std::vector<CheckpointDir> found;
  std::error_code ec;
  for (fs::directory_iterator it(run_checkpoints_dir(dir), ec), end; !ec && it != end;
       it.increment(ec)) {
    const int64_t named = step_number(it->path().filename().string());
    if (named < 0) continue;
    CheckpointDir c;
    c.path = it->path().string();
    c.trainer_state = has_trainer_state(it->path());
    c.model = path_exists(it->path() / "model.json");
    c.interactions = c.trainer_state ? checkpoint_interactions(c.path) : -1;
    if (c.interactions < 0) c.interactions = named;
    found.push_back(c);
  }
  const fs::path final_dir = run_final_dir(dir);
  if (has_trainer_state(final_dir)) {
    CheckpointDir c;
    c.path = final_dir.string();
    c.final = true;
    c.trainer_state = true;
    c.model = path_exists(final_dir / "model.json");
    c.interactions = checkpoint_interactions(c.path);
    found.push_back(c);
  }
  std::stable_sort(found.begin(), found.end(), [](const auto& a, const auto& b) {
    if (a.interactions != b.interactions) return a.interactions > b.interactions;
    return a.final && !b.final;
  });
  return found;
}

std::vector<CheckpointDir> model_checkpoints(const std::string& dir) {
  std::vector<CheckpointDir> out;
  for (const CheckpointDir& c : list_checkpoints(dir))
    if (!c.final && c.model) out.push_back(c);
  std::reverse(out.begin(), out.end());
  return out;
}

std::string newest_model_checkpoint(const std::string& dir) {
  const auto all = model_checkpoints(dir);
  return all.empty() ? std::string() : all.back().path;
}

std::string resolve_model_path(const std::string& path) {
  std::error_code ec;
  const auto st = fs::status(path, ec);
  if (ec && ec != std::errc::no_such_file_or_directory)
    throw InputError("model " + path + ": " + ec.message());
  if (!fs::exists(st)) throw InputError("model " + path + ": no such file or directory");
  const fs::path dir(path);
  if (regular_file(dir / "final" / "model.json")) return (dir / "final").string();
  if (regular_file(dir / "model.json")) return dir.string();
  if (is_run_dir(path)) {
    const std::string newest = newest_model_checkpoint(path);
    throw InputError("model " + path +
                     ": the run's final/ does not exist yet (it is still training, or was "
                     "stopped before its end); " +
                     (newest.empty() ? std::string("it has no checkpoint yet")
                                     : "its newest checkpoint is " + newest));
  }
  throw InputError("model " + path + ": not a model or run directory (no model.json)");
}

std::vector<EpisodeRow> read_run_progress(const std::string& dir) {
  const std::string csv = run_progress_path(dir);
  if (!path_exists(csv)) return {};
  return read_progress(csv);
}

std::vector<std::string> runs_below(const std::string& root, int depth) {
  std::vector<std::string> out;
  if (depth <= 0) {
    if (is_run_dir(root)) out.push_back(root);
    return out;
  }
  std::error_code ec;
  std::vector<std::string> children;
  for (fs::directory_iterator it(root, ec), end; !ec && it != end; it.increment(ec))
    if (it->is_directory(ec) &&
        it->path().filename().string().find(".replaced-") == std::string::npos)
      children.push_back(it->path().string());  // not a run moved aside by --force
  std::sort(children.begin(), children.end());
  for (const std::string& c : children)
    for (std::string& r : runs_below(c, depth - 1)) out.push_back(std::move(r));
  return out;
}

}  // namespace rodcarry
