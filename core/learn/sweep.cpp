#include "core/learn/sweep.h"

#include <toml++/toml.h>

#include <algorithm>
#include <charconv>
#include <cstdio>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "core/learn/model_file.h"
#include "core/learn/model_policy.h"
#include "core/learn/run.h"
#include "core/sim/error.h"
#include "core/sim/evaluator.h"
#include "core/sim/files.h"
#include "core/sim/progress.h"
#include "core/sim/run_dir.h"

namespace rodcarry {

namespace fs = std::filesystem;
using json = nlohmann::ordered_json;

namespace {

constexpr int64_t kMaxSweepBytes = 1 << 20;
constexpr size_t kMaxJobs = 100000;

// A TOML scalar as the text of a --set value.
std::optional<std::string> scalar_text(const toml::node& n) {
  if (auto v = n.value_exact<int64_t>()) return std::to_string(*v);
  if (auto v = n.value_exact<double>()) {
    char buf[64];
    auto r = std::to_chars(buf, buf + sizeof buf, *v);
    std::string s(buf, r.ptr);
    return s;
  }
  if (auto v = n.value_exact<bool>()) return std::string(*v ? "true" : "false");
  if (auto v = n.value_exact<std::string>()) return *v;
  return std::nullopt;
}

// Flattens a table of (possibly nested) keys: [set.train] steps = 1 and
// [set] "train.steps" = 1 are the same key.
void flatten(const toml::table& t, const std::string& prefix,
             std::vector<std::pair<std::string, const toml::node*>>& out) {
  for (auto&& [k, v] : t) {
    const std::string key =
        prefix.empty() ? std::string(k.str()) : prefix + "." + std::string(k.str());
    if (auto sub = v.as_table())
      flatten(*sub, key, out);
    else
      out.push_back({key, &v});
  }
}

std::string format_number(double v) {
  char buf[64];
  auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

std::vector<CellResult> spec_cells(const SweepEval& e) {
  std::vector<CellResult> out;
  for (auto d : e.starts)
    for (double s : e.state_noise)
      for (double p : e.action_random) {
        CellResult c;
        c.starts = d;
        c.state_noise = s;
        c.action_random = p;
        c.trials = e.trials;
        out.push_back(c);
      }
  return out;
}

json eval_json_of(const SweepEval& e) {
  json starts = json::array();
  for (auto d : e.starts) starts.push_back(name_of(d));
  return {{"trials", e.trials},
          {"seed", e.seed},
          {"starts", starts},
          {"state_noise", e.state_noise},
          {"action_random", e.action_random}};
}

}  // namespace

SweepSpec parse_sweep(const std::string& text, const std::string& source,
                      const std::string& base_dir) {
  const std::string where = "sweep " + source + ": ";
  toml::table root;
  try {
    root = toml::parse(text, source);
  } catch (const toml::parse_error& e) {
    std::ostringstream os;
    os << where << e.description() << " (line " << e.source().begin.line << ")";
    throw InputError(os.str());
  }
  SweepSpec spec;
  spec.source = source;
  for (auto&& [k, v] : root) {
    const std::string key(k.str());
    if (key != "learners" && key != "seeds" && key != "config" && key != "set" && key != "grid" &&
        key != "eval")
      throw InputError(where + "unknown key '" + key +
                       "' (accepted: learners, seeds, config, set, grid, eval)");
  }
  // learners
  const toml::array* learners = root["learners"].as_array();
  if (!learners || learners->empty())
    throw InputError(where + "'learners' must be a non-empty list of " + names_list<Algo>());
  for (const auto& n : *learners) {
    const auto name = n.value<std::string>();
    const auto algo = name ? parse_name<Algo>(*name) : std::nullopt;
    if (!algo)
      throw InputError(where + "learners: '" + name.value_or("?") + "' is not one of " +
                       names_list<Algo>());
    if (std::find(spec.learners.begin(), spec.learners.end(), *algo) != spec.learners.end())
      throw InputError(where + "learners: '" + *name + "' is listed twice");
    spec.learners.push_back(*algo);
  }
  // seeds: a list, or a range { from, to }
  const toml::node* seeds = root.get("seeds");
  if (!seeds)
    throw InputError(where +
                     "'seeds' is missing (a list like [1, 2, 3] or a range { from = 1, to = 5 })");
  if (auto arr = seeds->as_array()) {
    for (const auto& n : *arr) {
      const auto v = n.value_exact<int64_t>();
      if (!v || *v < 0)
        throw InputError(where + "seeds: every seed must be a non-negative integer");
      spec.seeds.push_back(uint64_t(*v));
    }
  } else if (auto range = seeds->as_table()) {
    for (auto&& [k, v] : *range) {
      (void)v;
      if (k.str() != "from" && k.str() != "to")
        throw InputError(where + "seeds: unknown key '" + std::string(k.str()) +
                         "' in the range (accepted: from, to)");
    }
    const auto from = (*range)["from"].value_exact<int64_t>(),
               to = (*range)["to"].value_exact<int64_t>();
    if (!from || !to || *from < 0 || *to < *from || *to - *from >= int64_t(kMaxJobs))
      throw InputError(where + "seeds: a range needs integers 0 <= from <= to (at most " +
                       std::to_string(kMaxJobs) + " seeds)");
    for (int64_t s = *from; s <= *to; ++s) spec.seeds.push_back(uint64_t(s));
  } else {
    throw InputError(where +
                     "'seeds' must be a list like [1, 2, 3] or a range { from = 1, to = 5 }");
  }
  if (spec.seeds.empty()) throw InputError(where + "'seeds' is empty: give at least one seed");
  if (std::set<uint64_t>(spec.seeds.begin(), spec.seeds.end()).size() != spec.seeds.size())
    throw InputError(where + "seeds: a seed is listed twice");
  // config: a base config file, relative to the sweep file
  if (const toml::node* c = root.get("config")) {
    const auto path = c->value<std::string>();
    if (!path || path->empty())
      throw InputError(where + "'config' must be the path of a TOML config file");
    const fs::path p = fs::path(*path).is_absolute() ? fs::path(*path) : fs::path(base_dir) / *path;
    spec.base_config = p.lexically_normal().string();
  }
  Config base = spec.base_config.empty() ? Config{} : load_config(spec.base_config);
  // set: fixed overrides
  if (const toml::node* s = root.get("set")) {
    const toml::table* t = s->as_table();
    if (!t) throw InputError(where + "'set' must be a table of config keys");
    std::vector<std::pair<std::string, const toml::node*>> kv;
    flatten(*t, "", kv);
    for (const auto& [key, node] : kv) {
      const auto text = scalar_text(*node);
      if (!text) throw InputError(where + "[set] " + key + " must be a number, string or boolean");
      const std::string a = key + "=" + *text;
      if (key == "train.algo")
        throw InputError(where +
                         "[set] train.algo: the learners are given by 'learners' (every "
                         "job sets train.algo to its learner)");
      try {
        apply_override(base, a);
      } catch (const InputError& e) {
        throw InputError(where + "[set] " + std::string(e.what()).substr(6));  // drop "--set "
      }
      spec.sets.push_back(a);
    }
  }
  // grid: every combination is one config
  std::vector<std::pair<std::string, std::vector<std::string>>> axes;
  if (const toml::node* g = root.get("grid")) {
    const toml::table* t = g->as_table();
    if (!t)
      throw InputError(where + "'grid' must be a table of config keys, each with a list of values");
    std::vector<std::pair<std::string, const toml::node*>> kv;
    flatten(*t, "", kv);
    // Count the combinations before building any: a small file can name
    // billions of them (7 keys of 10 values are 10 million configs).
    size_t combinations = 1;
    for (const auto& [key, node] : kv) {
      const toml::array* values = node->as_array();
      if (!values || values->empty())
        throw InputError(where + "[grid] " + key + " must be a non-empty list of values");
      if (key == "train.algo")
        throw InputError(where +
                         "[grid] train.algo: the learners are given by 'learners' (every "
                         "job sets train.algo to its learner)");
      for (const std::string& s : spec.sets)
        if (s.compare(0, key.size() + 1, key + "=") == 0)
          throw InputError(where + "[grid] " + key +
                           " is also in [set]: a key is either fixed ([set]) or varied ([grid])");
      combinations *= values->size();
      if (combinations * spec.learners.size() * spec.seeds.size() > kMaxJobs)
        throw InputError(where + "[grid] makes more than " + std::to_string(kMaxJobs) +
                         " jobs (its combinations × learners × seeds)");
    }
    for (const auto& [key, node] : kv) {
      const toml::array* values = node->as_array();
      std::vector<std::string> texts;
      std::vector<Config> seen;
      for (const auto& v : *values) {
        const auto text = scalar_text(v);
        if (!text)
          throw InputError(where + "[grid] " + key +
                           ": every value must be a number, string or boolean");
        Config trial = base;
        try {
          apply_override(trial, key + "=" + *text);
          validate(trial);
        } catch (const InputError& e) {
          std::string m = e.what();
          if (m.rfind("--set ", 0) == 0) m = m.substr(6);
          throw InputError(where + "[grid] " + m);
        }
        // Two values that make the same config (3 and 3.0, say) would be two
        // identical jobs on one run directory.
        for (size_t i = 0; i < seen.size(); ++i)
          if (config_differences(trial, seen[i]).empty())
            throw InputError(where + "[grid] " + key + ": the value " + *text + " is listed twice" +
                             (texts[i] != *text ? " (as " + texts[i] + ")" : std::string()));
        seen.push_back(trial);
        texts.push_back(*text);
      }
      axes.push_back({key, texts});
    }
  }
  spec.configs.push_back({"base", {}});
  if (!axes.empty()) {
    spec.configs.clear();
    std::vector<size_t> at(axes.size(), 0);
    for (;;) {
      SweepConfig c;
      for (size_t a = 0; a < axes.size(); ++a) {
        const std::string s = axes[a].first + "=" + axes[a].second[at[a]];
        c.sets.push_back(s);
        c.name += (a ? "," : "") + s;
      }
      spec.configs.push_back(c);
      size_t a = axes.size();
      while (a > 0 && ++at[a - 1] == axes[a - 1].second.size()) at[--a] = 0;
      if (a == 0) break;
    }
  }
  // eval
  if (const toml::node* e = root.get("eval")) {
    const toml::table* t = e->as_table();
    if (!t)
      throw InputError(where +
                       "'eval' must be a table (trials, seed, starts, state_noise, action_random)");
    for (auto&& [k, v] : *t) {
      const std::string key(k.str());
      if (key == "trials") {
        const auto n = v.value_exact<int64_t>();
        if (!n || *n < 1 || *n > 10000000)
          throw InputError(where + "eval.trials must be an integer in [1, 10000000]");
        spec.eval.trials = int(*n);
      } else if (key == "seed") {
        const auto n = v.value_exact<int64_t>();
        if (!n || *n < 0) throw InputError(where + "eval.seed must be a non-negative integer");
        spec.eval.seed = uint64_t(*n);
      } else if (key == "starts") {
        const toml::array* a = v.as_array();
        if (!a || a->empty())
          throw InputError(where + "eval.starts must be a non-empty list of " +
                           names_list<StartDistribution>());
        spec.eval.starts.clear();
        for (const auto& x : *a) {
          const auto s = x.value<std::string>();
          const auto d = s ? parse_name<StartDistribution>(*s) : std::nullopt;
          if (!d)
            throw InputError(where + "eval.starts: '" + s.value_or("?") + "' is not one of " +
                             names_list<StartDistribution>());
          if (std::find(spec.eval.starts.begin(), spec.eval.starts.end(), *d) !=
              spec.eval.starts.end())
            throw InputError(where + "eval.starts: '" + *s + "' is listed twice");
          spec.eval.starts.push_back(*d);
        }
      } else if (key == "state_noise" || key == "action_random") {
        const toml::array* a = v.as_array();
        const double hi = key == "state_noise" ? 10.0 : 1.0;
        if (!a || a->empty())
          throw InputError(where + "eval." + key + " must be a non-empty list of numbers");
        std::vector<double> xs;
        for (const auto& x : *a) {
          const auto d = x.value<double>();
          if (!d || !(*d >= 0 && *d <= hi))
            throw InputError(where + "eval." + key + ": every value must be a number in [0, " +
                             format_number(hi) + "]");
          if (std::find(xs.begin(), xs.end(), *d) != xs.end())
            throw InputError(where + "eval." + key + ": " + format_number(*d) + " is listed twice");
          xs.push_back(*d);
        }
        (key == "state_noise" ? spec.eval.state_noise : spec.eval.action_random) = xs;
      } else {
        throw InputError(where + "unknown key 'eval." + key +
                         "' (accepted: trials, seed, starts, state_noise, action_random)");
      }
    }
  }
  if (spec.configs.size() * spec.learners.size() * spec.seeds.size() > kMaxJobs)
    throw InputError(where + "more than " + std::to_string(kMaxJobs) + " jobs");
  return spec;
}

SweepSpec load_sweep(const std::string& path) {
  const std::string text = read_file(path, kMaxSweepBytes, "sweep");
  return parse_sweep(text, path, fs::path(path).parent_path().string());
}

std::string sweep_toml(const SweepSpec& spec) {
  std::ostringstream os;
  os << "# rodcarry sweep, as parsed from " << spec.source << "\n";
  os << "learners = [";
  for (size_t i = 0; i < spec.learners.size(); ++i)
    os << (i ? ", " : "") << '"' << name_of(spec.learners[i]) << '"';
  os << "]\nseeds = [";
  for (size_t i = 0; i < spec.seeds.size(); ++i) os << (i ? ", " : "") << spec.seeds[i];
  os << "]\n";
  if (!spec.base_config.empty())
    os << "config = " << toml::value<std::string>(spec.base_config) << "\n";
  os << "\n[set]\n";
  for (const auto& s : spec.sets) {
    const auto eq = s.find('=');
    os << toml::value<std::string>(s.substr(0, eq)) << " = "
       << toml::value<std::string>(s.substr(eq + 1)) << "\n";
  }
  os << "\n[configs]  # one per grid combination\n";
  for (const auto& c : spec.configs) os << "# " << c.name << "\n";
  os << "\n[eval]\ntrials = " << spec.eval.trials << "\nseed = " << spec.eval.seed
     << "\nstarts = [";
  for (size_t i = 0; i < spec.eval.starts.size(); ++i)
    os << (i ? ", " : "") << '"' << name_of(spec.eval.starts[i]) << '"';
  os << "]\nstate_noise = [";
  for (size_t i = 0; i < spec.eval.state_noise.size(); ++i)
    os << (i ? ", " : "") << format_number(spec.eval.state_noise[i]);
  os << "]\naction_random = [";
  for (size_t i = 0; i < spec.eval.action_random.size(); ++i)
    os << (i ? ", " : "") << format_number(spec.eval.action_random[i]);
  os << "]\n";
  return os.str();
}

std::vector<SweepJob> sweep_jobs(const SweepSpec& spec) {
  // Seed-major: every learner's first seed comes before any learner's second,
  // so a sweep stopped part-way already speaks for every learner.
  std::vector<SweepJob> jobs;
  for (const auto& c : spec.configs)
    for (uint64_t s : spec.seeds)
      for (Algo a : spec.learners) {
        SweepJob j;
        j.index = int(jobs.size());
        j.config = &c;
        j.learner = a;
        j.seed = s;
        j.id = c.name + "/" + name_of(a) + "__" + std::to_string(s);
        jobs.push_back(j);
      }
  return jobs;
}

Config job_config(const SweepSpec& spec, const SweepJob& job) {
  Config c = spec.base_config.empty() ? Config{} : load_config(spec.base_config);
  for (const auto& s : spec.sets) apply_override(c, s);
  for (const auto& s : job.config->sets) apply_override(c, s);
  c.train.algo = job.learner;
  validate(c);
  return resolved(c);  // the learner's own values written out, as the run records them
}

std::optional<std::string> sweep_mismatch(const SweepSpec& now, const SweepSpec& old) {
  if (eval_json_of(now.eval) != eval_json_of(old.eval)) return std::string("its [eval] differs");
  if (now.sets != old.sets) return std::string("its [set] overrides differ");
  if (now.base_config != old.base_config) return std::string("its base config differs");
  std::set<std::string> ids;
  for (const auto& j : sweep_jobs(now)) ids.insert(j.id);
  for (const auto& j : sweep_jobs(old))
    if (!ids.count(j.id))
      return "it has no job " + j.id + " (a changed sweep must keep every old job)";
  return std::nullopt;
}

std::string job_dir(const std::string& out, const SweepJob& job) {
  return (fs::path(out) / "runs" / job.id).string();
}

std::optional<ConfigMismatch> job_config_mismatch(const std::string& out, const SweepSpec& spec,
                                                  const SweepJob& job) {
  const std::string dir = job_dir(out, job);
  const fs::path path = run_config_path(dir);
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) return std::nullopt;
  const std::string new_out = "use a new --out for this sweep";
  Config had;
  try {
    had = load_run_config(path.string());
  } catch (const InputError& e) {
    return ConfigMismatch{std::string("its config.toml does not load here (") + e.what() + ")",
                          new_out};
  }
  const Config want = job_config(spec, job);
  const auto diff = config_differences(want, had);
  if (diff.empty()) return std::nullopt;
  Config same_lag = had;  // does the run differ in train.ensemble_lag only?
  same_lag.train.ensemble_lag = want.train.ensemble_lag;
  if (config_differences(want, same_lag).empty())
    return ConfigMismatch{
        diff.front(), "only its final/ depends on that key: rodcarry train --resume " + dir +
                          " --set train.ensemble_lag=" + std::to_string(want.train.ensemble_lag) +
                          " brings the run to it (a complete run's final/ is rebuilt without "
                          "training), or " +
                          new_out};
  return ConfigMismatch{diff.front(), new_out};
}

namespace {
json result_to_json(const JobResult& r, const SweepEval& e) {
  json cells = json::array();
  for (const auto& c : r.cells) {
    json x = {{"starts", name_of(c.starts)},
              {"state_noise", c.state_noise},
              {"action_random", c.action_random},
              {"trials", c.trials},
              {"success", c.success},
              {"success_rate", c.success_rate}};
    if (c.delta_q) x["delta_q"] = *c.delta_q;
    cells.push_back(x);
  }
  return {{"id", r.id},
          {"interactions", r.interactions},
          {"episodes", r.episodes},
          {"train_seconds", r.train_seconds},
          {"model", r.model},
          {"eval", eval_json_of(e)},
          {"cells", cells}};
}
}  // namespace

std::optional<JobResult> finished_job(const std::string& out, const SweepSpec& spec,
                                      const SweepJob& job) {
  const std::string path = (fs::path(job_dir(out, job)) / "result.json").string();
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) return std::nullopt;
  try {
    const auto j =
        json::parse(read_file(path, kMaxSweepBytes, "job result"));  // ordered, as written
    if (j.at("eval") != eval_json_of(spec.eval) || j.at("id").get<std::string>() != job.id)
      return std::nullopt;
    // Made from another final/ (or, with no "model", by a build that did not record it): evaluated
    // again.
    const std::string model = model_fingerprint(job_dir(out, job));
    if (!j.contains("model") || j["model"].get<std::string>() != model) return std::nullopt;
    JobResult r;
    r.id = job.id;
    r.model = model;
    r.interactions = j.at("interactions").get<int64_t>();
    r.episodes = j.at("episodes").get<int64_t>();
    r.train_seconds = j.at("train_seconds").get<double>();
    try {
      if (auto rec = read_run_record(job_dir(out, job))) r.time_to_policy = rec->time_to_policy;
    } catch (const InputError&) {
      // a damaged run.json: the result stands, without its time to policy
    }
    const auto want = spec_cells(spec.eval);
    const auto& cells = j.at("cells");
    if (cells.size() != want.size()) return std::nullopt;
    for (size_t i = 0; i < want.size(); ++i) {
      CellResult c = want[i];
      const auto& x = cells[i];
      if (x.at("starts").get<std::string>() != name_of(c.starts)) return std::nullopt;
      c.trials = x.at("trials").get<int>();
      c.success = x.at("success").get<int>();
      c.success_rate = x.at("success_rate").get<double>();
      if (x.contains("delta_q")) c.delta_q = x["delta_q"].get<double>();
      r.cells.push_back(c);
    }
    return r;
  } catch (const std::exception&) {
    return std::nullopt;  // damaged: the job's evaluation is run again
  }
}

std::optional<JobResult> run_job(const std::string& out, const SweepSpec& spec, const SweepJob& job,
                                 const std::atomic<bool>* stop, int eval_threads,
                                 JobProgress* progress,
                                 const std::function<void(const std::string&)>& say) {
  const Config config = job_config(spec, job);
  const std::string dir = job_dir(out, job);
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw IoError("cannot create " + dir + ": " + ec.message());
  RunSetup setup;
  setup.dir = dir;
  setup.stop = stop;
  setup.say = [&](const std::string& text) {
    if (say) say(job.id + ": " + text);
  };
  if (progress) progress->total = config.train.steps;
  const bool complete = train_run(config, job.seed, setup, [&](const Run& run) {
    if (progress) progress->interactions = run.trainer().interactions();
  });
  if (!complete) return std::nullopt;
  JobResult r;
  r.model = model_fingerprint(dir);
  LoadedModel model = load_model(dir);
  r.id = job.id;
  r.interactions = model.meta.interactions * model.meta.trainings;  // every member's
  r.episodes = model.meta.episodes;
  // The progress is each member's count against train.steps (a member's length).
  if (progress) progress->interactions = model.meta.interactions;
  const auto rows = read_progress(run_progress_path(dir));
  r.train_seconds = rows.empty() ? 0 : rows.back().wall_time;
  if (auto rec = read_run_record(dir)) r.time_to_policy = rec->time_to_policy;
  ModelPolicy policy(std::move(model), config.task);
  for (CellResult c : spec_cells(spec.eval)) {
    EvalOptions opt;
    opt.trials = spec.eval.trials;
    opt.seed = spec.eval.seed;
    opt.distribution = c.starts;
    opt.state_noise = c.state_noise;
    opt.action_random = c.action_random;
    opt.threads = eval_threads;
    opt.stop = stop;
    const EvalResult e = evaluate(config.task, policy, opt);
    if (e.stopped) return std::nullopt;
    c.success = e.success;
    c.success_rate = e.success_rate;
    c.delta_q = e.delta_q_mean;
    r.cells.push_back(c);
  }
  write_file_atomically((fs::path(dir) / "result.json").string(),
                        result_to_json(r, spec.eval).dump(1) + "\n");
  return r;
}

std::vector<SummaryRow> summarize_sweep(const SweepSpec& spec,
                                        const std::vector<JobResult>& results) {
  std::map<std::string, const JobResult*> by_id;
  for (const auto& r : results) by_id[r.id] = &r;
  std::vector<SummaryRow> rows;
  const auto jobs = sweep_jobs(spec);
  const auto cells = spec_cells(spec.eval);
  for (const auto& c : spec.configs)
    for (Algo a : spec.learners)
      for (size_t k = 0; k < cells.size(); ++k) {
        SummaryRow row;
        row.config = c.name;
        row.learner = a;
        row.cell = cells[k];
        double dq = 0, inter = 0, secs = 0;
        bool all_dq = true;
        for (uint64_t s : spec.seeds) {
          const std::string id = c.name + "/" + name_of(a) + "__" + std::to_string(s);
          auto it = by_id.find(id);
          if (it == by_id.end()) continue;
          const CellResult& x = it->second->cells.at(k);
          row.seeds.push_back(s);
          row.rates.push_back(x.success_rate);
          all_dq = all_dq && x.delta_q.has_value();
          if (x.delta_q) dq += *x.delta_q;
          inter += double(it->second->interactions);
          secs += it->second->train_seconds;
        }
        if (row.seeds.empty()) continue;
        Eigen::VectorXd v =
            Eigen::Map<const Eigen::VectorXd>(row.rates.data(), Eigen::Index(row.rates.size()));
        row.success = summarize(v);
        // A success rate is in [0, 1]; so is what its interval can claim.
        row.success.ci95 = {std::max(0.0, row.success.ci95.lo), std::min(1.0, row.success.ci95.hi)};
        row.cell.success_rate = row.success.mean;
        Eigen::Index lo = 0, hi = 0;
        v.minCoeff(&lo);
        v.maxCoeff(&hi);
        row.worst_seed = row.seeds[size_t(lo)];
        row.best_seed = row.seeds[size_t(hi)];
        const double n = double(row.seeds.size());
        if (all_dq) row.delta_q = dq / n;
        row.interactions = inter / n;
        row.train_seconds = secs / n;
        rows.push_back(row);
      }
  return rows;
}

std::vector<PolicyTimeSummary> summarize_time_to_policy(const SweepSpec& spec,
                                                        const std::vector<JobResult>& results) {
  std::map<std::string, const JobResult*> by_id;
  for (const auto& r : results) by_id[r.id] = &r;
  std::vector<PolicyTimeSummary> out;
  for (const auto& c : spec.configs)
    for (Algo a : spec.learners)
      for (double level : kPolicyLevels) {
        PolicyTimeSummary s;
        s.config = c.name;
        s.learner = a;
        s.level = level;
        std::vector<double> inter, secs;
        for (uint64_t seed : spec.seeds) {
          auto it = by_id.find(c.name + "/" + name_of(a) + "__" + std::to_string(seed));
          if (it == by_id.end()) continue;
          ++s.seeds;
          for (const PolicyTime& p : it->second->time_to_policy)
            if (p.level == level) {
              s.reached_by.push_back(seed);
              inter.push_back(double(p.interactions));
              secs.push_back(p.seconds);
            }
        }
        if (s.seeds == 0) continue;
        s.interactions =
            summarize(Eigen::Map<const Eigen::VectorXd>(inter.data(), Eigen::Index(inter.size())));
        s.seconds =
            summarize(Eigen::Map<const Eigen::VectorXd>(secs.data(), Eigen::Index(secs.size())));
        out.push_back(s);
      }
  return out;
}

std::vector<SweepCurve> sweep_curves(const std::string& out, const SweepSpec& spec, int points) {
  std::vector<SweepCurve> curves;
  const auto jobs = sweep_jobs(spec);
  for (const auto& c : spec.configs)
    for (Algo a : spec.learners) {
      std::vector<std::vector<EpisodeRow>> runs;
      int64_t longest = 0;
      for (const auto& j : jobs) {
        if (j.config != &c || j.learner != a) continue;
        try {
          runs.push_back(read_progress(run_progress_path(job_dir(out, j))));
          if (!runs.back().empty()) longest = std::max(longest, runs.back().back().step);
        } catch (const InputError&) {
        }
      }
      if (runs.empty() || longest == 0) continue;
      SweepCurve curve;
      curve.config = c.name;
      curve.learner = a;
      std::vector<std::vector<float>> success;
      for (const auto& r : runs) success.push_back(windowed_success(r));
      for (int k = 1; k <= points; ++k) {
        const int64_t at = longest * k / points;
        std::vector<float> v;
        for (size_t r = 0; r < runs.size(); ++r) {
          // The last episode that ended at or before `at`.
          auto it = std::upper_bound(runs[r].begin(), runs[r].end(), at,
                                     [](int64_t s, const EpisodeRow& row) { return s < row.step; });
          if (it == runs[r].begin()) continue;
          v.push_back(success[r][size_t(it - runs[r].begin()) - 1]);
        }
        if (v.empty()) continue;
        std::sort(v.begin(), v.end());
        auto q = [&](double p) {
          const double pos = p * double(v.size() - 1);
          const size_t i = size_t(pos);
          const double f = pos - double(i);
          return float(i + 1 < v.size() ? v[i] * (1 - f) + v[i + 1] * f : v[i]);
        };
        curve.x.push_back(float(at));
        curve.median.push_back(q(0.5));
        curve.q25.push_back(q(0.25));
        curve.q75.push_back(q(0.75));
      }
      curves.push_back(curve);
    }
  return curves;
}

std::string summary_csv(const std::vector<SummaryRow>& rows) {
  std::string out =
      "config,learner,starts,state_noise,action_random,seeds,trials,mean_success,std,ci95_lo,ci95_"
      "hi,worst_seed,"
      "worst_success,best_seed,best_success,mean_delta_q,mean_interactions\n";
  char buf[512];
  for (const auto& r : rows) {
    std::snprintf(
        buf, sizeof buf, "\"%s\",%s,%s,%.3f,%.3f,%zu,%d,%.6f,%.6f,%.6f,%.6f,%llu,%.6f,%llu,%.6f,",
        r.config.c_str(), name_of(r.learner), name_of(r.cell.starts), r.cell.state_noise,
        r.cell.action_random, r.seeds.size(), r.cell.trials, r.success.mean, r.success.std,
        r.success.ci95.lo, r.success.ci95.hi, (unsigned long long)r.worst_seed, r.success.min,
        (unsigned long long)r.best_seed, r.success.max);
    out += buf;
    if (r.delta_q) {
      std::snprintf(buf, sizeof buf, "%.6f", *r.delta_q);
      out += buf;
    }
    std::snprintf(buf, sizeof buf, ",%.1f\n", r.interactions);
    out += buf;
  }
  return out;
}

std::string summary_json(const SweepSpec& spec, const std::vector<SummaryRow>& rows,
                         const std::vector<JobResult>& results) {
  json j;
  j["sweep"] = spec.source;
  j["statistics"] =
      "per row: the final models' greedy success of each seed; mean, sample standard deviation (n "
      "- 1), and the 95 % "
      "interval of the mean from Student's t with n - 1 degrees of freedom";
  json out = json::array();
  for (const auto& r : rows) {
    json x = {{"config", r.config},
              {"learner", name_of(r.learner)},
              {"starts", name_of(r.cell.starts)},
              {"state_noise", r.cell.state_noise},
              {"action_random", r.cell.action_random},
              {"trials", r.cell.trials},
              {"seeds", r.seeds},
              {"success", r.rates},
              {"mean_success", r.success.mean},
              {"std", r.success.std},
              {"ci95", {r.success.ci95.lo, r.success.ci95.hi}},
              {"worst", {{"seed", r.worst_seed}, {"success", r.success.min}}},
              {"best", {{"seed", r.best_seed}, {"success", r.success.max}}},
              {"mean_interactions", r.interactions},
              {"mean_train_seconds", r.train_seconds}};
    if (r.delta_q) x["mean_delta_q"] = *r.delta_q;
    out.push_back(x);
  }
  j["rows"] = out;
  json ttp = json::array();
  for (const auto& s : summarize_time_to_policy(spec, results)) {
    json x = {{"config", s.config},
              {"learner", name_of(s.learner)},
              {"level", s.level},
              {"seeds", s.seeds},
              {"reached_by", s.reached_by}};
    if (!s.reached_by.empty()) {
      x["mean_interactions"] = s.interactions.mean;
      x["ci95_interactions"] = {s.interactions.ci95.lo, s.interactions.ci95.hi};
      x["worst_interactions"] = s.interactions.max;
      x["mean_seconds"] = s.seconds.mean;
      x["ci95_seconds"] = {s.seconds.ci95.lo, s.seconds.ci95.hi};
      x["worst_seconds"] = s.seconds.max;
    }
    ttp.push_back(x);
  }
  j["time_to_policy"] = ttp;
  json jobs = json::array();
  for (const auto& r : results) jobs.push_back(result_to_json(r, spec.eval));
  j["jobs"] = jobs;
  return j.dump(1) + "\n";
}

}  // namespace rodcarry
