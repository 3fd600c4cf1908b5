// The controls on the right: a status box of fixed height, tabs (Training,
// Placement, Replay, Model, Runs) whose content never moves what is around
// it, and the Q-values now at the bottom.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "core/sim/error.h"
#include "core/sim/geometry.h"
#include "core/sim/run_dir.h"
#include "ui/app.h"
#include "ui/fonts.h"
#include "ui/plot.h"
#include "ui/readouts.h"

namespace rodcarry::ui {

namespace fs = std::filesystem;

namespace {
constexpr ImGuiInputTextFlags kEnter = ImGuiInputTextFlags_EnterReturnsTrue;

void tooltip(const char* text) {
  if (ImGui::IsItemHovered()) ImGui::SetTooltip("%s", text);
}

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}
// `text` in at most `max_lines` lines of `width` pixels: broken at spaces
// where it can be, inside a word (a long path) where it must, and the last
// line ending in "…" when text is left over.
std::vector<std::string> wrapped_lines(const std::string& text, float width, int max_lines) {
  auto w = [](const std::string& t) { return ImGui::CalcTextSize(t.c_str()).x; };
  auto next_char = [&](size_t i) {
    do ++i;
    while (i < text.size() && (static_cast<unsigned char>(text[i]) & 0xC0) == 0x80);
    return i;
  };
  std::vector<std::string> lines;
  size_t i = 0;
  while (i < text.size() && int(lines.size()) < max_lines) {
    while (i < text.size() && text[i] == ' ') ++i;
    if (i == text.size()) break;
    // The last line allowed: all that is left, cut with "…" if it does not fit.
    if (int(lines.size()) == max_lines - 1) {
      lines.push_back(elided(text.substr(i), width));
      break;
    }
    size_t end = i, last_space = std::string::npos;
    while (end < text.size()) {
      const size_t n = next_char(end);
      if (w(text.substr(i, n - i)) > width) break;
      if (text[end] == ' ') last_space = end;
      end = n;
    }
    if (end < text.size() && last_space != std::string::npos && last_space > i) end = last_space;
    if (end == i) end = next_char(i);  // not even one character fits: show it anyway
    lines.push_back(text.substr(i, end - i));
    i = end;
  }
  return lines;
}
// A frame's pose as a start at rest: rod centre and angle, both headings.
InitialCondition start_of(const Frame& f) {
  return {f.rod.x, f.rod.y, f.rod.theta, f.robots[0].theta, f.robots[1].theta};
}
}  // namespace

void App::draw_controls(const Snapshot& s) {
  const float lh = ImGui::GetTextLineHeightWithSpacing();
  // Status: always three lines high, whatever it says; the whole text on hover.
  {
    const std::string head = activity_line(s);
    ImGui::TextUnformatted(head.c_str());
    const bool mine =
        !message_.empty();  // said after the status it stands over (App::frame clears it)
    const std::string text = mine ? message_ : s.status;
    const bool red = mine ? message_error_ : bool(s.error);
    const ImVec2 p = ImGui::GetCursorScreenPos();
    const float w = ImGui::GetContentRegionAvail().x;
    ImGui::PushStyleColor(
        ImGuiCol_Text, red ? ImVec4(0.8f, 0.1f, 0.1f, 1) : ImGui::GetStyle().Colors[ImGuiCol_Text]);
    ImGui::PushClipRect(p, ImVec2(p.x + w, p.y + 2 * lh), true);
    const std::vector<std::string> lines = wrapped_lines(text, w, 2);
    for (size_t k = 0; k < lines.size(); ++k)
      ImGui::GetWindowDrawList()->AddText(ImVec2(p.x, p.y + float(k) * lh),
                                          ImGui::GetColorU32(ImGuiCol_Text), lines[k].c_str());
    ImGui::PopClipRect();
    ImGui::PopStyleColor();
    ImGui::SetCursorScreenPos(ImVec2(p.x, p.y + 2 * lh));
    ImGui::Dummy(ImVec2(w, 1));
    if (ImGui::IsMouseHoveringRect(p, ImVec2(p.x + w, p.y + 2 * lh)) && !text.empty()) {
      ImGui::BeginTooltip();
      ImGui::PushTextWrapPos(ImGui::GetFontSize() * 30);
      ImGui::TextUnformatted(text.c_str());
      ImGui::PopTextWrapPos();
      ImGui::EndTooltip();
    }
  }
  ImGui::Separator();
  // Tabs.
  const char* tabs[] = {"Training", "Placement", "Replay", "Model", "Runs", "Observe"};
  const float tabs_right = ImGui::GetWindowPos().x + ImGui::GetWindowContentRegionMax().x;
  for (int i = 0; i < int(std::size(tabs)); ++i) {
    // On the row while it fits, else on the next (a large UI scale).
    if (i && ImGui::GetItemRectMax().x + ImGui::GetStyle().ItemSpacing.x +
                     ImGui::CalcTextSize(tabs[i]).x + 2 * ImGui::GetStyle().FramePadding.x <=
                 tabs_right)
      ImGui::SameLine();
    const bool on = controls_.tab == i;
    if (on) ImGui::PushStyleColor(ImGuiCol_Button, ImGui::GetStyle().Colors[ImGuiCol_ButtonActive]);
    if (ImGui::Button(tabs[i])) {
      controls_.tab = i;
      if (i == 4) plots_.tab = 1;
      if (i == 3 && !s.versions.empty()) plots_.tab = 2;
    }
    if (on) ImGui::PopStyleColor();
    remember(std::string("tab ") + tabs[i]);
  }
  const float q_height = 13 * lh;
  const float tab_h = std::max(6 * lh, ImGui::GetContentRegionAvail().y - q_height);
  ImGui::BeginChild("tab", ImVec2(0, tab_h), false);
  switch (controls_.tab) {
    case 0:
      draw_training_tab(s);
      break;
    case 1:
      draw_placement_tab(s);
      break;
    case 2:
      draw_replay_tab(s);
      break;
    case 5:
      draw_observe_tab(s);
      break;
    case 3:
      draw_model_tab(s);
      break;
    default:
      draw_runs_tab();
      break;
  }
  ImGui::EndChild();
  ImGui::Separator();
  draw_q_panel(s, q_height);
}

void App::draw_training_tab(const Snapshot& s) {
  ImGui::BeginDisabled(s.has_trainer);
  ImGui::SetNextItemWidth(ImGui::GetFontSize() * 10);
  ImGui::Combo("algorithm", &controls_.algo, EnumNames<Algo>::names.data(),
               int(EnumNames<Algo>::names.size()));
  ImGui::EndDisabled();
  const std::initializer_list<const char*> kStartStop = {"Start training", "Stop"};
  if (!s.has_trainer) {
    if (steady_button("Start training", kStartStop)) {
      const Algo a = Algo(controls_.algo);
      act([&](PendingCommands& c) { c.start_training = a; });
    }
    tooltip(
        "A new run directory (runs/gui__<algo>__<time> under the folder the app was started in, or "
        "gui --out DIR for the first run): the same files as `rodcarry train`");
  } else {
    // Off while the run writes its checkpoint and final/ (a second Stop would do nothing).
    ImGui::BeginDisabled(s.stopping);
    if (steady_button("Stop", kStartStop)) {
      act([](PendingCommands& c) { c.stop = true; });
      say("stopping…");  // at once; the session says what it writes when it takes the command
    }
    ImGui::EndDisabled();
  }
  if (s.has_trainer)
    tooltip("Saves a checkpoint and final/; the scene then runs the model just trained");
  remember("start");
  ImGui::SameLine();
  const bool running = s.activity == Activity::Training || s.activity == Activity::Watching;
  if (steady_button(running ? "Pause" : "Resume", {"Pause", "Resume"})) pause_or_resume(s);
  tooltip("Space");
  remember("pause");
  ImGui::SameLine();
  ImGui::BeginDisabled(running);
  if (ImGui::Button("Step")) act([](PendingCommands& c) { c.single_step = true; });
  ImGui::EndDisabled();
  tooltip("One step of the paused episode or training (→)");
  ImGui::SameLine();
  if (ImGui::Button("Reset")) controls_.confirm_reset = true;
  tooltip("Clears the plots and the replay list (asks first)");
  remember("reset");
  if (controls_.confirm_reset) {
    ImGui::OpenPopup("Reset?");
    controls_.confirm_reset = false;
  }
  if (ImGui::BeginPopupModal("Reset?", nullptr, ImGuiWindowFlags_AlwaysAutoResize)) {
    ImGui::TextUnformatted(s.has_trainer ? "Stop the training run (its checkpoint and final/ are "
                                           "saved)\nand clear the plots and the replay list?"
                                         : "Clear the plots and the replay list?");
    if (ImGui::Button("Reset")) {
      act([](PendingCommands& c) { c.reset = true; });
      replay_.record.reset();
      ImGui::CloseCurrentPopup();
    }
    ImGui::SameLine();
    if (ImGui::Button("Cancel")) ImGui::CloseCurrentPopup();
    ImGui::EndPopup();
  }
  ImGui::SameLine();
  ImGui::BeginDisabled(s.has_trainer || !s.has_policy);
  if (ImGui::Button("New episode")) act([](PendingCommands& c) { c.new_episode = true; });
  ImGui::EndDisabled();
  tooltip("The loaded policy from a random start anywhere in the room");
  // Speed.
  const auto& speeds = app_speeds();
  for (size_t i = 0; i < speeds.size(); ++i)
    if (speeds[i] == s.speed) controls_.speed = int(i);
  const std::string label = speed_label(speeds[size_t(controls_.speed)]);
  ImGui::SetNextItemWidth(ImGui::GetFontSize() * 10);
  if (ImGui::BeginCombo("speed", label.c_str())) {
    for (size_t i = 0; i < speeds.size(); ++i) {
      const std::string l = speed_label(speeds[i]);
      if (ImGui::Selectable(l.c_str(), int(i) == controls_.speed)) {
        const double v = speeds[i];
        act([v](PendingCommands& c) { c.speed = v; });
      }
    }
    ImGui::EndCombo();
  }
  // Two lines whatever the counts (3 M interactions and 35 k episodes fit at 100 %).
  const std::string eps = s.epsilon ? fmt("%.3f", *s.epsilon) : "—",
                    loss = s.loss ? fmt("%.4g", *s.loss) : "—";
  if (s.members > 1) {
    ImGui::Text("interactions %lld × %d members", (long long)s.interactions, s.members);
    ImGui::Text("episodes %lld in all   ε %s   loss %s", (long long)s.episodes, eps.c_str(),
                loss.c_str());
  } else {
    ImGui::Text("interactions %lld   episodes %lld", (long long)s.interactions,
                (long long)s.episodes);
    ImGui::Text("ε %s   loss %s", eps.c_str(), loss.c_str());
  }
  ImGui::Text("%s env steps/s%s", s.steps_per_s ? fmt("%.0f", *s.steps_per_s).c_str() : "—",
              s.members > 1 ? " per member" : "");
  if (s.has_trainer || !s.run_dir.empty()) {
    ImGui::TextUnformatted(validation_line(s).c_str());
    for (const std::string& line : time_to_policy_lines(s)) ImGui::TextUnformatted(line.c_str());
  }
  // After the run has ended the counts above are its last ones.
  if (!s.run_dir.empty())
    ImGui::TextWrapped("%s: %s", s.has_trainer ? "run" : "last run", s.run_dir.c_str());
  remember("training end");
}

void App::draw_placement_tab(const Snapshot& s) {
  if (ImGui::Checkbox("place the robots by hand", &placement_.on)) {
    // Placing starts from the pose on screen (the live or replayed step), at
    // rest; at the end of a finished episode, from the start it ran from (its
    // end, out of the room or at a wall, is no start to edit).
    int step = 0;
    const EpisodeRecord* ep = shown(s, step);
    if (placement_.on && ep && step >= 0 && step < int(ep->frames.size())) {
      if (ep->outcome != Outcome::Running && step == int(ep->frames.size()) - 1) step = 0;
      placement_.pose = start_of(ep->frames[size_t(step)]);
    }
    replay_.record.reset();
    placement_.branch.reset();
  }
  remember("place checkbox");
  if (placement_.on && placement_.branch) {
    ImGui::SameLine();
    ImGui::TextDisabled("a branch of #%llu at step %d",
                        (unsigned long long)placement_.branch->record, placement_.branch->step);
    tooltip(
        "Run the policy from here runs it as a branch of that episode, from this pose at rest\n"
        "(velocities zero), drawn beside the original with both Q-curves");
  }
  // The fields are always there (greyed out and empty when not placing):
  // clicking a case below moves nothing. All four are drags: a click never
  // sets a value by where it lands; double-click (or Ctrl+click) types one.
  ImGui::BeginDisabled(!placement_.on);
  const char* metres = placement_.on ? "%.2f" : "";
  const char* degrees = placement_.on ? "%.0f deg" : "";
  float v[2] = {float(placement_.pose.x), float(placement_.pose.y)};
  const float w = -ImGui::GetFontSize() * 8;
  ImGui::SetNextItemWidth(w);
  if (ImGui::DragFloat2("rod centre (m)", v, 0.02f, -6, 6, metres))
    placement_.pose.x = v[0], placement_.pose.y = v[1];
  tooltip(
      "x, y in metres from the room's centre, y towards the north wall (the door is south).\n"
      "Drag sideways, or double-click (Ctrl+click) to type a value");
  // An angle in degrees, unclamped while dragged or typed and wrapped to
  // (-180, 180]: dragging on past 180 turns on to -179.
  auto angle = [&](const char* label, double& radians) {
    float deg = float(radians * 180 / kPi);
    ImGui::SetNextItemWidth(w);
    if (ImGui::DragFloat(label, &deg, 0.5f, 0, 0, degrees))
      radians = wrap_angle(double(deg) * kPi / 180);
    remember(label);
    tooltip(
        "In degrees, 0 = east, counter-clockwise. Drag sideways, or double-click (Ctrl+click) to "
        "type a value");
  };
  angle("rod angle φ", placement_.pose.phi);
  angle("robot 1 heading", placement_.pose.theta1);
  angle("robot 2 heading", placement_.pose.theta2);
  remember("sliders");
  ImGui::EndDisabled();
  // One line for the verdict, whatever its length: a long one ends in "…", whole in its tooltip.
  const auto problem = placement_problem(config_.task, placement_.pose);
  const std::string verdict = !placement_.on ? ""
                              : problem      ? "invalid: " + problem->message
                                             : "valid start";
  ImGui::PushStyleColor(ImGuiCol_Text,
                        problem ? ImVec4(0.85f, 0.1f, 0.15f, 1) : ImVec4(0.15f, 0.6f, 0.25f, 1));
  const ImVec2 p = ImGui::GetCursorScreenPos();
  ImGui::PushClipRect(
      p,
      ImVec2(p.x + ImGui::GetContentRegionAvail().x, p.y + ImGui::GetTextLineHeightWithSpacing()),
      true);
  ImGui::TextUnformatted(elided(verdict, ImGui::GetContentRegionAvail().x).c_str());
  ImGui::PopClipRect();
  ImGui::PopStyleColor();
  if (!verdict.empty()) tooltip(verdict.c_str());
  ImGui::BeginDisabled(!placement_.on || problem.has_value() || !(s.has_policy || s.has_trainer));
  if (ImGui::Button("Run the policy from here")) {
    const InitialCondition ic = placement_.pose;
    // A case's start as placed by its button (not edited since) is named after it in the replay
    // list.
    std::string name;
    for (size_t i = 0; i < cases_.size() && name.empty(); ++i)
      if (cases_[i].start == ic) name = "case " + std::to_string(i + 1);
    if (placement_.branch) {  // the edited start of a branch: run as that branch
      BranchRequest b = *placement_.branch;
      b.edited = ic;
      keep_original(b.source);
      act([b](PendingCommands& c) { c.branch = b; });
    } else {
      act([ic, name](PendingCommands& c) {
        c.run_from = ic;
        c.run_from_name = name;
      });
    }
    placement_.on = false;
    placement_.branch.reset();
  }
  ImGui::EndDisabled();
  tooltip("Runs the policy greedily from this start; the finished episode stays on screen");
  remember("run from here");
  ImGui::TextUnformatted(options_.cases_heading.c_str());
  if (!cases_error_.empty()) ImGui::TextWrapped("%s", cases_error_.c_str());
  for (size_t i = 0; i < cases_.size(); ++i) {
    if (i % 5) ImGui::SameLine();
    const std::string l = "case " + std::to_string(i + 1);
    if (ImGui::Button(l.c_str())) {
      enter_placement(cases_[i].start);
      say(l + " placed: " + with_glyph_note(cases_[i].name));
    }
    remember(l);
    tooltip(with_glyph_note(cases_[i].name).c_str());
  }
  ImGui::SetNextItemWidth(-ImGui::GetFontSize() * 6);
  const bool enter = ImGui::InputText("presets file", controls_.presets_path,
                                      sizeof controls_.presets_path, kEnter);
  remember("presets file");
  const bool add = ImGui::Button("Add placement to file");
  tooltip("Appends this start to the presets file (Enter in the field: load it)");
  remember("add preset");
  if (add) {
    if (auto pr = placement_problem(config_.task, placement_.pose))
      say("not saved: " + pr->message, true);
    else
      append_presets({{"", placement_.pose}});
  }
  ImGui::SameLine();
  if (ImGui::Button("Load file") || enter) {
    try {
      placement_.user_presets = load_presets(controls_.presets_path, config_.task);
      placement_.user_presets_file = controls_.presets_path;
      say("loaded " + count_of(placement_.user_presets.size(), "preset") + " from " +
          std::string(controls_.presets_path));
    } catch (const std::exception& e) {
      say(e.what(), true);
    }
  }
  remember("load presets");
  for (size_t i = 0; i < placement_.user_presets.size(); ++i) {
    if (i % 4) ImGui::SameLine();
    if (ImGui::Button((placement_.user_presets[i].name + "##u" + std::to_string(i)).c_str())) {
      enter_placement(placement_.user_presets[i].start);
      say(with_glyph_note(placement_.user_presets[i].name) + " of " + placement_.user_presets_file +
          " placed");
    }
    if (!font_has_glyphs(ImGui::GetFont(), placement_.user_presets[i].name))
      tooltip((placement_.user_presets[i].name +
               ": the UI font has no glyph for some of its characters")
                  .c_str());
  }
}

void App::append_presets(std::vector<Preset> added) {
  const std::string path = controls_.presets_path;
  try {
    // A file that is there but does not load is left as it is: nothing of
    // it is lost to an append.
    std::error_code ec;
    std::vector<Preset> all;
    if (std::filesystem::exists(path, ec)) all = load_presets(path, config_.task);
    const size_t before = all.size();
    // A start the file already holds (written at full precision, so it reads
    // back equal) is not written again: saving a list twice adds nothing.
    size_t there = 0, n = 0;
    for (Preset& p : added) {
      if (std::any_of(all.begin(), all.end(),
                      [&](const Preset& q) { return q.start == p.start; })) {
        ++there;
        continue;
      }
      if (p.name.empty()) p.name = "start " + std::to_string(all.size() + 1);
      all.push_back(std::move(p));
      ++n;
    }
    // What this append added, and what the file holds now.
    const size_t wrote = n ? save_presets(path, all) : before;
    const size_t kept = std::min(n, wrote > before ? wrote - before : size_t(0));
    say("added " + count_of(kept, "preset") + " to " + path + " (" + std::to_string(wrote) +
        " in the file" + (there ? "; " + std::to_string(there) + " already there" : "") +
        (wrote < all.size() ? "; its size limit left " + std::to_string(all.size() - wrote) + " out"
                            : "") +
        ")");
  } catch (const std::exception& e) {
    say(std::string("not saved: ") + e.what(), true);
  }
}

void App::draw_replay_tab(const Snapshot& s) {
  if (s.recorded.empty() && s.failures.empty() && replay_.pinned.empty() && !replay_.record) {
    ImGui::TextDisabled("no finished episode yet");
    return;
  }
  if (ImGui::Selectable("live", !replay_.record)) replay_.record.reset();
  remember("replay live");
  // Which list: the last finished, the watched failures, the pinned.
  using List = ReplayState::List;
  const std::pair<List, std::string> lists[] = {
      {List::Recent, "recent"},
      {List::Failures, "failures (" + std::to_string(s.failures.size()) + ")"},
      {List::Pinned, "pinned (" + std::to_string(replay_.pinned.size()) + ")"}};
  for (const auto& [list, name] : lists) {
    if (list != List::Recent) ImGui::SameLine();
    if (ImGui::RadioButton(name.c_str(), replay_.list == list)) {
      replay_.list = list;
      replay_.rows.clear();
    }
    remember(list == List::Recent     ? "replay recent"
             : list == List::Failures ? "replay failures"
                                      : "replay pinned");
  }
  tooltip(
      "recent: the last episodes finished; failures: every watched episode that hit a wall or\n"
      "ran out of time (the last 200); pinned: those you pinned (Pin, beside Play)");
  // Newest first; each row is one record (by id), not a position: it shows
  // the same episode while training adds newer ones. While the mouse is on
  // the tab (or within a couple of characters of it, on its way in) the rows
  // hold still, those of when it came, so that a click lands on the episode
  // aimed at however fast new ones finish; a line under the list says how
  // many newer ones wait.
  const ImVec2 mouse = ImGui::GetIO().MousePos, wp = ImGui::GetWindowPos(),
               ws = ImGui::GetWindowSize();
  const float near = 2 * ImGui::GetFontSize();
  // Only while episodes stream in (watching or training): paused, the one
  // episode that ends (a branch, a placed run) is listed at once.
  const bool streaming = s.activity == Activity::Watching || s.activity == Activity::Training;
  const bool hold = streaming && mouse.x >= wp.x - near && mouse.x <= wp.x + ws.x + near &&
                    mouse.y >= wp.y - near && mouse.y <= wp.y + ws.y + near;
  std::deque<std::shared_ptr<const EpisodeRecord>> now;
  if (replay_.list == List::Recent) now.assign(s.recorded.begin(), s.recorded.end());
  if (replay_.list == List::Failures) now.assign(s.failures.begin(), s.failures.end());
  if (replay_.list == List::Pinned) now.assign(replay_.pinned.begin(), replay_.pinned.end());
  // (The pinned list changes only by the user's hand: shown as it is.)
  if (!hold || replay_.rows.empty() || replay_.rows_of != replay_.list ||
      replay_.list == List::Pinned) {
    replay_.rows = now;
    replay_.rows_of = replay_.list;
  }
  const uint64_t newest_held = replay_.rows.empty() ? 0 : replay_.rows.back()->id;
  const size_t waiting = size_t(
      std::count_if(now.begin(), now.end(), [&](const auto& r) { return r->id > newest_held; }));
  replay_.waiting = waiting;
  ImGui::BeginChild("replay list", ImVec2(0, ImGui::GetTextLineHeightWithSpacing() * 9), true);
  if (replay_.rows.empty())
    ImGui::TextDisabled(replay_.list == List::Failures ? "no watched episode has failed yet"
                        : replay_.list == List::Pinned ? "none pinned yet"
                                                       : "none finished yet");
  bool held_listed = false;
  for (int i = int(replay_.rows.size()) - 1; i >= 0; --i) {
    const auto r = replay_.rows[size_t(i)];
    held_listed = held_listed || (replay_.record && replay_.record->id == r->id);
    // What tells rows apart first (where it began, the outcome, the steps
    // driven and pulled), the policy last: a row cut short keeps the rest.
    const auto driven =
        std::count_if(r->driven.begin(), r->driven.end(), [](uint8_t d) { return d; });
    const auto pulled =
        std::count_if(r->perturbed.begin(), r->perturbed.end(), [](uint8_t d) { return d; });
    std::string l = "#" + std::to_string(r->id) + "  ";
    if (!r->start.empty()) l += r->start + ": ";
    l += std::string(outcome_name(r->outcome)) + ", " + std::to_string(r->steps) + " steps";
    if (driven) l += ", " + std::to_string(driven) + " driven";
    if (pulled) l += ", " + std::to_string(pulled) + " pulled";
    if (replay_.is_pinned(r->id) && replay_.list != List::Pinned) l += ", pinned";
    l += " · " + r->source;
    // A row longer than the list ends in "…"; the whole of it is in its tooltip.
    const std::string shown = elided(l, ImGui::GetContentRegionAvail().x);
    if (ImGui::Selectable((shown + "##" + std::to_string(r->id)).c_str(),
                          replay_.record && replay_.record->id == r->id)) {
      replay_.record = r;
      replay_.step = 0;
      replay_.playing = false;
      placement_.on = false;
    }
    if (shown != l && ImGui::IsItemHovered()) ImGui::SetTooltip("%s", l.c_str());
    if (i == int(replay_.rows.size()) - 1) remember("replay newest row");
  }
  if (replay_.record && !held_listed)
    ImGui::TextDisabled("#%llu (not in this list, kept while shown)",
                        (unsigned long long)replay_.record->id);
  ImGui::EndChild();
  remember("replay list");
  // Always a line (empty when nothing waits), so that nothing below moves.
  if (waiting > 0)
    ImGui::TextDisabled(
        "%s", elided(count_of(waiting, "newer episode") + ", listed when the mouse leaves this tab",
                     ImGui::GetContentRegionAvail().x)
                  .c_str());
  else
    ImGui::TextUnformatted(" ");
  remember("replay waiting");
  {
    // Where these episodes began, as presets: `gui --presets FILE` (or Load
    // file in the Placement tab) brings them back as case buttons. Always
    // there (greyed out for the recent list), so nothing below it moves.
    ImGui::BeginDisabled(replay_.list == List::Recent || replay_.rows.empty());
    const bool save = ImGui::SmallButton("Save their starts to the presets file");
    ImGui::EndDisabled();
    if (save) {
      std::vector<Preset> starts;
      for (const auto& r : replay_.rows)
        starts.push_back(
            {"#" + std::to_string(r->id) + " " + outcome_name(r->outcome), r->tape.start});
      append_presets(std::move(starts));
    }
    if (ImGui::IsItemHovered(ImGuiHoveredFlags_AllowWhenDisabled))
      ImGui::SetTooltip(
          "Appends the start of every episode in the failures or pinned list to the presets\n"
          "file named in the Placement tab; gui --presets FILE shows them as case buttons");
    remember("replay save starts");
  }
  if (replay_.record) {
    const auto& r = *replay_.record;
    const int last = std::max(0, int(r.frames.size()) - 1);
    if (steady_button(replay_.playing ? "Pause##replay" : "Play##replay", {"Pause", "Play"})) {
      replay_.playing = !replay_.playing;
      if (replay_.playing && replay_.step >= last) replay_.step = 0;  // from the start again
    }
    tooltip(
        "Plays the episode at real time (a step per frame while recording, so the video holds "
        "every step)");
    remember("replay play");
    ImGui::SameLine();
    const bool pinned = replay_.is_pinned(r.id);
    if (steady_button(pinned ? "Unpin" : "Pin", {"Pin", "Unpin"})) {
      if (pinned)
        replay_.pinned.erase(std::remove_if(replay_.pinned.begin(), replay_.pinned.end(),
                                            [&](const auto& p) { return p->id == r.id; }),
                             replay_.pinned.end());
      else
        replay_.pinned.push_back(replay_.record);
      replay_.rows.clear();
    }
    tooltip("Keeps this episode in the pinned list for as long as the app runs");
    remember("replay pin");
    ImGui::SameLine();
    ImGui::SetNextItemWidth(-ImGui::GetFontSize() * 3);
    ImGui::SliderInt("step", &replay_.step, 0, last);
    tooltip("← and → step through it");
    ImGui::Text("%s in %d steps, %.1f m, ΔQ %.2f", outcome_name(r.outcome), r.steps, r.distance,
                r.delta_q);
    ImGui::Checkbox("edit the placement first", &controls_.edit_branch);
    remember("edit branch");
    tooltip(
        "Off: the exact state at this step (poses and velocities). On: this pose as a new start at "
        "rest, to edit "
        "in the Placement tab before running");
    ImGui::SameLine();
    ImGui::BeginDisabled(r.tape.actions.empty() || !(s.has_policy || s.has_trainer));
    if (ImGui::Button("Branch here")) {
      if (controls_.edit_branch) {
        const auto held = replay_.record;
        enter_placement(
            start_of(r.frames[size_t(std::clamp(replay_.step, 0, int(r.frames.size()) - 1))]));
        placement_.branch = BranchRequest{r.id, replay_.step, std::nullopt, held};
        controls_.tab = 1;
        say("edit the placement, then Run the policy from here: the branch of #" +
            std::to_string(r.id) + " starts at rest (velocities zero), beside its original");
      } else {
        BranchRequest b{r.id, replay_.step, std::nullopt, replay_.record};
        keep_original(b.source);
        act([b](PendingCommands& c) { c.branch = b; });
        replay_.record.reset();
      }
    }
    ImGui::EndDisabled();
    tooltip(
        "Runs the policy on from this step; the branch is drawn beside the original, with both "
        "Q-curves");
    remember("branch");
  }
}

void App::draw_observe_tab(const Snapshot& s) {
  int step = 0;
  const EpisodeRecord* ep = placement_.on ? nullptr : shown(s, step);
  const auto seen1 = ep ? seen_at(*ep, step, 0) : std::nullopt;
  if (!seen1) {
    ImGui::TextWrapped(placement_.on ? "A placed start has not been seen yet: run the policy from "
                                       "it, then replay it here."
                                     : "No episode on screen yet.");
    return;
  }
  ImGui::TextWrapped(
      "What each robot's network read at step %d (its 18 inputs); on the scene, each robot's "
      "view of the bodies: a cross where it sees each, an arrow for its velocity over 0.5 s.",
      step);
  const char* heads[] = {"", "x m", "y m", "θ °", "vx m/s", "vy m/s", "ω °/s"};
  for (int r = 0; r < 2; ++r) {
    const auto seen = r == 0 ? seen1 : seen_at(*ep, step, 1);
    ImGui::PushStyleColor(
        ImGuiCol_Text, ImGui::ColorConvertU32ToFloat4(r == 0 ? colors::kRobot1 : colors::kRobot2));
    ImGui::Text("robot %d sees", r + 1);
    ImGui::PopStyleColor();
    if (!ImGui::BeginTable(r == 0 ? "seen1" : "seen2", 7,
                           ImGuiTableFlags_SizingStretchProp | ImGuiTableFlags_RowBg))
      continue;
    for (const char* h : heads) ImGui::TableSetupColumn(h);
    ImGui::TableHeadersRow();
    const std::string bodies[] = {"itself", "the rod", "robot " + std::to_string(2 - r)};
    for (int b = 0; b < 3; ++b) {
      ImGui::TableNextRow();
      ImGui::TableNextColumn();
      ImGui::TextUnformatted(bodies[b].c_str());
      for (const std::string& c : observation_cells(seen->data() + 6 * b)) {
        ImGui::TableNextColumn();
        ImGui::TextUnformatted(c.c_str());
      }
    }
    ImGui::EndTable();
    remember(r == 0 ? "observe robot 1" : "observe robot 2");
  }
}

void App::draw_model_tab(const Snapshot& s) {
  ImGui::TextWrapped("policy: %s%s", s.has_policy ? s.model_source.c_str() : "none",
                     s.model_is_run ? " (the model of the run just trained)" : "");
  const float w = -ImGui::GetFontSize() * 5;
  ImGui::SetNextItemWidth(w);
  bool enter =
      ImGui::InputText("##model", controls_.model_path, sizeof controls_.model_path, kEnter);
  ImGui::SameLine();
  if (ImGui::Button("Load") || enter) {
    const std::string p = controls_.model_path;
    act([p](PendingCommands& c) { c.load_model = p; });
  }
  tooltip("A model directory, or a run directory (its final/)");
  remember("load");
  ImGui::SetNextItemWidth(w);
  enter = ImGui::InputText("##save", controls_.save_path, sizeof controls_.save_path, kEnter);
  ImGui::SameLine();
  if (ImGui::Button("Save") || enter) save_model();
  tooltip("Saves the current model (Ctrl+S)");
  remember("save");
  ImGui::Separator();
  ImGui::TextUnformatted("model versions of a run (its checkpoints):");
  ImGui::SetNextItemWidth(w);
  enter = ImGui::InputText("##versions", controls_.versions_path, sizeof controls_.versions_path,
                           kEnter);
  ImGui::SameLine();
  if (ImGui::Button("Open") || enter) {
    const std::string p = controls_.versions_path;
    act([p](PendingCommands& c) { c.open_versions = p; });
    plots_.chosen_versions.clear();
    plots_.tab = 2;
  }
  tooltip(
      "A run directory: its checkpoints/step_<N>/, best/ and final/ value the replayed episode");
  if (!s.versions.empty()) {
    ImGui::TextDisabled("%s", s.versions_run.c_str());
    for (size_t i = 0; i < s.versions.size(); ++i) {
      bool on = std::find(plots_.chosen_versions.begin(), plots_.chosen_versions.end(), int(i)) !=
                plots_.chosen_versions.end();
      const std::string l =
          s.versions[i].name + " (" + fmt("%.2f", double(s.versions[i].interactions) / 1e6) + " M)";
      if (ImGui::Checkbox(l.c_str(), &on)) {
        if (on)
          plots_.chosen_versions.push_back(int(i));
        else
          plots_.chosen_versions.erase(
              std::remove(plots_.chosen_versions.begin(), plots_.chosen_versions.end(), int(i)),
              plots_.chosen_versions.end());
        std::sort(plots_.chosen_versions.begin(), plots_.chosen_versions.end());
        plots_.versions_for = 0;
        plots_.tab = 2;
      }
    }
    if (!replay_.record) ImGui::TextDisabled("replay an episode to see its Q-curves by version");
  }
}

void App::draw_runs_tab() {
  ImGui::TextWrapped(
      "Overlay the training curves of runs: a run directory, or a sweep directory (one curve per "
      "config, "
      "median and quartiles of its seeds).");
  ImGui::SetNextItemWidth(-ImGui::GetFontSize() * 4);
  const bool enter =
      ImGui::InputText("##runs", controls_.runs_path, sizeof controls_.runs_path, kEnter);
  ImGui::SameLine();
  if (ImGui::Button("Add") || enter) {
    try {
      add_runs(controls_.runs_path);
      plots_.tab = 1;
    } catch (const std::exception& e) {
      say(e.what(), true);
    }
  }
  remember("add runs");
  for (size_t i = 0; i < plots_.loaded.size(); ++i) {
    ImGui::PushID(int(i));
    if (ImGui::SmallButton("remove")) {
      plots_.loaded.erase(plots_.loaded.begin() + long(i));
      ImGui::PopID();
      break;
    }
    ImGui::SameLine();
    ImGui::TextColored(ImGui::ColorConvertU32ToFloat4(plots_.loaded[i].color), "%s (%zu run%s)",
                       plots_.loaded[i].name.c_str(), plots_.loaded[i].runs.size(),
                       plots_.loaded[i].runs.size() == 1 ? "" : "s");
    ImGui::PopID();
  }
}

void App::add_runs(const std::string& path) {
  static const ImU32 palette[] = {IM_COL32(38, 110, 220, 255), IM_COL32(232, 118, 28, 255),
                                  IM_COL32(40, 150, 70, 255),  IM_COL32(150, 60, 170, 255),
                                  IM_COL32(200, 40, 60, 255),  IM_COL32(20, 150, 160, 255)};
  std::error_code ec;
  if (!fs::is_directory(path, ec)) throw InputError("runs: " + path + " is not a directory");
  auto colour = [&] { return palette[plots_.loaded.size() % 6]; };
  // A run, or a folder with a progress.csv alone (the curves need no more).
  if (is_run_dir(path) || fs::is_regular_file(run_progress_path(path), ec)) {
    LoadedRun r{fs::path(path).filename().string(), path, {read_run_progress(path)}, colour()};
    plots_.loaded.push_back(std::move(r));
    say("added the run " + path);
    return;
  }
  if (!fs::is_directory(fs::path(path) / "runs", ec))
    throw InputError("runs: " + path +
                     " is neither a run (run.json, progress.csv) nor a sweep (runs/)");
  // A sweep: runs/<config>/<learner>__<seed>/ — one group per config and learner.
  std::map<std::string, std::vector<std::string>> groups;
  for (const std::string& d : runs_below((fs::path(path) / "runs").string(), 2)) {
    const fs::path j(d);
    const std::string n = j.filename().string();
    const auto cut = n.rfind("__");
    if (cut == std::string::npos) continue;
    groups[j.parent_path().filename().string() + " " + n.substr(0, cut)].push_back(d);
  }
  if (groups.empty()) throw InputError("runs: " + path + "/runs holds no run directories");
  for (auto& [name, dirs] : groups) {
    LoadedRun r{name, path, {}, colour()};
    for (const auto& d : dirs) r.runs.push_back(read_run_progress(d));
    plots_.loaded.push_back(std::move(r));
  }
  say("added " + count_of(groups.size(), "group") + " of the sweep " + path);
}

}  // namespace rodcarry::ui
