#include "ui/readouts.h"

#include <algorithm>
#include <cstdio>

namespace rodcarry::ui {

namespace {
std::string millions(int64_t n) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f M", double(n) / 1e6);
  return buf;
}
std::string duration(double seconds) {
  char buf[32];
  if (seconds < 60)
    std::snprintf(buf, sizeof buf, "%.0f s", seconds);
  else
    std::snprintf(buf, sizeof buf, "%.1f min", seconds / 60);
  return buf;
}
}  // namespace

std::string validation_line(const Snapshot& s) {
  if (s.select_every <= 0) return "validation off (train.select_every = 0)";
  const std::string per = s.members > 1 ? " per member" : "";
  if (s.validated_at < 0 || s.validation < 0)
    return "validation: first at " + millions(s.select_every) + " interactions" + per;
  char buf[48];
  std::snprintf(buf, sizeof buf, "validation %.3f at ", s.validation);
  return buf + millions(s.validated_at) + per + " (every " + millions(s.select_every) + ")";
}

std::vector<std::string> time_to_policy_lines(const Snapshot& s) {
  std::vector<std::string> out;
  if (s.select_every <= 0) return out;
  for (double level : kPolicyLevels) {
    char head[32];
    std::snprintf(head, sizeof head, "reached %.2f: ", level);
    const PolicyTime* hit = nullptr;
    for (const PolicyTime& p : s.time_to_policy)
      if (p.level == level) hit = &p;
    if (!hit)
      out.push_back(std::string(head) + "not yet");
    else
      out.push_back(head + millions(hit->interactions) +
                    (s.members > 1 ? " interactions in all, " : " interactions, ") +
                    duration(hit->seconds));
  }
  return out;
}

std::optional<std::array<float, kObsSize>> seen_at(const EpisodeRecord& ep, int step, int robot) {
  const int per = 2 * kObsSize;
  const int n = int(ep.observations.size()) / per;
  if (n == 0 || robot < 0 || robot > 1) return std::nullopt;
  const int k = std::clamp(step, 0, n - 1);
  std::array<float, kObsSize> o;
  std::copy_n(ep.observations.begin() + size_t(k) * per + size_t(robot) * kObsSize, kObsSize,
              o.begin());
  return o;
}

std::array<std::string, 6> observation_cells(const float* six) {
  constexpr double kDeg = 180.0 / 3.14159265358979323846;
  std::array<std::string, 6> out;
  char b[32];
  for (int i = 0; i < 6; ++i) {
    const bool angle = i == 2 || i == 5;
    std::snprintf(b, sizeof b, angle ? "%.0f" : "%.2f", angle ? six[i] * kDeg : double(six[i]));
    out[size_t(i)] = std::string(b) == "-0" || std::string(b) == "-0.00" ? std::string(b + 1) : b;
  }
  return out;
}

}  // namespace rodcarry::ui
