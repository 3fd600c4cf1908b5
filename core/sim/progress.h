#pragma once
// progress.csv of a run directory (docs/design.md §7): one row per learner
// episode. The format has one owner: this file writes and reads it.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace rodcarry {

struct EpisodeRow {
  int64_t episode = 0, step = 0;   // 1-based episode; interactions at its end
  double ret = 0, avg_return = 0;  // paper reward; avg is R̄_m over all episodes so far
  int success = 0;
  double epsilon = 0, loss = 0, mean_max_q = 0;
  double delta_q = 0;    // NaN (an empty field) for the centralized learner
  double wall_time = 0;  // seconds of training so far (resumes continue the count)
};

std::string progress_header();
// One row, without the newline.
std::string progress_line(const EpisodeRow& r);

// Parses a progress.csv. Throws InputError naming the file and line of a bad row.
// Rows after `last_episode` are not read; nor is a last line without its
// newline (a write cut short by a full disk or a kill).
std::vector<EpisodeRow> parse_progress(const std::string& text, const std::string& path,
                                       int64_t last_episode = INT64_MAX);
std::vector<EpisodeRow> read_progress(const std::string& path, int64_t last_episode = INT64_MAX);
// The last complete row of a progress.csv (std::nullopt when it has none, or
// the file is missing or does not read): where a run stands.
std::optional<EpisodeRow> last_progress_row(const std::string& path);

// Success over the last `window` rows before and including row i (the
// "success(100)" curve of the app and reports).
std::vector<float> windowed_success(const std::vector<EpisodeRow>& rows, int window = 100);

}  // namespace rodcarry
