#include "core/sim/progress.h"

#include <cmath>
#include <cstdio>
#include <sstream>

#include "core/sim/error.h"
#include "core/sim/files.h"
#include "core/sim/parse.h"

namespace rodcarry {

namespace {
constexpr int kColumns = 10;
constexpr int64_t kMaxProgressBytes = int64_t(1) << 31;  // 2 GB: far past any run
}  // namespace

std::string progress_header() {
  return "episode,step,return,avg_return,success,epsilon,loss,mean_max_q,delta_q,wall_time";
}

std::string progress_line(const EpisodeRow& r) {
  char buf[256];
  std::snprintf(buf, sizeof buf, "%lld,%lld,%.4f,%.4f,%d,%.5f,%.6g,%.5g,", (long long)r.episode,
                (long long)r.step, r.ret, r.avg_return, r.success, r.epsilon, r.loss, r.mean_max_q);
  std::string s = buf;
  if (std::isfinite(r.delta_q)) {
    std::snprintf(buf, sizeof buf, "%.5g", r.delta_q);
    s += buf;
  }
  std::snprintf(buf, sizeof buf, ",%.3f", r.wall_time);
  return s + buf;
}

std::vector<EpisodeRow> parse_progress(const std::string& text, const std::string& path,
                                       int64_t last_episode) {
  const auto complete = text.rfind('\n');
  std::istringstream in(complete == std::string::npos ? text : text.substr(0, complete + 1));
  std::string line;
  if (!std::getline(in, line) || line != progress_header())
    throw InputError("progress " + path + ": the first line is not the header " +
                     progress_header());
  std::vector<EpisodeRow> rows;
  int number = 1;
  while (std::getline(in, line)) {
    ++number;
    if (line.empty()) continue;
    if (int64_t(rows.size()) >= last_episode) break;
    std::string f[kColumns];
    int n = 0;
    size_t at = 0;
    for (; n < kColumns; ++n) {
      const size_t comma = line.find(',', at);
      f[n] = line.substr(at, comma == std::string::npos ? std::string::npos : comma - at);
      if (comma == std::string::npos) {
        ++n;
        break;
      }
      at = comma + 1;
    }
    auto bad = [&](const std::string& why) {
      return InputError("progress " + path + " line " + std::to_string(number) + ": " + why);
    };
    if (n != kColumns)
      throw bad("expected " + std::to_string(kColumns) + " comma-separated fields");
    EpisodeRow r;
    const auto ep = parse_integer<int64_t>(f[0]), st = parse_integer<int64_t>(f[1]);
    const auto su = parse_integer<int>(f[4]);
    const auto ret = parse_double(f[2]), avg = parse_double(f[3]), eps = parse_double(f[5]);
    const auto loss = parse_double(f[6]), q = parse_double(f[7]), wall = parse_double(f[9]);
    if (!ep || !st || !su || !ret || !avg || !eps || !loss || !q || !wall || *ep < 1 || *st < 0)
      throw bad("a field is not a number of its column");
    r.episode = *ep, r.step = *st, r.success = *su, r.ret = *ret, r.avg_return = *avg,
    r.epsilon = *eps;
    r.loss = *loss, r.mean_max_q = *q, r.wall_time = *wall;
    if (f[8].empty()) {
      r.delta_q = NAN;
    } else {
      const auto dq = parse_double(f[8]);
      if (!dq) throw bad("delta_q is not a number");
      r.delta_q = *dq;
    }
    rows.push_back(r);
  }
  return rows;
}

std::vector<EpisodeRow> read_progress(const std::string& path, int64_t last_episode) {
  return parse_progress(read_file(path, kMaxProgressBytes, "progress"), path, last_episode);
}

std::optional<EpisodeRow> last_progress_row(const std::string& path) {
  try {
    const std::string text = read_file(path, kMaxProgressBytes, "progress");
    const auto end = text.rfind('\n');
    if (end == std::string::npos || end == 0) return std::nullopt;
    const auto start = text.rfind('\n', end - 1);
    const std::string line = text.substr(start == std::string::npos ? 0 : start + 1,
                                         end - (start == std::string::npos ? 0 : start + 1));
    if (line == progress_header()) return std::nullopt;
    const auto rows = parse_progress(progress_header() + "\n" + line + "\n", path);
    if (rows.empty()) return std::nullopt;
    return rows.back();
  } catch (const InputError&) {
    return std::nullopt;
  }
}

std::vector<float> windowed_success(const std::vector<EpisodeRow>& rows, int window) {
  std::vector<float> out;
  out.reserve(rows.size());
  double sum = 0;
  for (size_t i = 0; i < rows.size(); ++i) {
    sum += rows[i].success;
    if (i >= size_t(window)) sum -= rows[i - size_t(window)].success;
    out.push_back(float(sum / double(std::min(i + 1, size_t(window)))));
  }
  return out;
}

}  // namespace rodcarry
