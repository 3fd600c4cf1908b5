#pragma once
// Drawing of the task on an ImDrawList: room, walls, doorway, robots (disc,
// heading, wheels), rod, trajectories. The same code draws the live app and
// the headless PNGs. World metres map to screen pixels through SceneTransform
// (y up in the world, down on the screen).
#include <imgui.h>

#include <vector>

#include "core/learn/snapshot.h"
#include "core/sim/config.h"
#include "core/sim/env.h"

namespace rodcarry::ui {

namespace colors {
constexpr ImU32 kBackground = IM_COL32(250, 250, 246, 255);
constexpr ImU32 kFloor = IM_COL32(236, 234, 224, 255);
constexpr ImU32 kWall = IM_COL32(72, 74, 86, 255);
constexpr ImU32 kRobot1 = IM_COL32(38, 110, 220, 255);
constexpr ImU32 kRobot2 = IM_COL32(232, 118, 28, 255);
constexpr ImU32 kRod = IM_COL32(60, 60, 60, 255);
constexpr ImU32 kInvalid = IM_COL32(220, 30, 40, 255);
constexpr ImU32 kText = IM_COL32(30, 30, 34, 255);
constexpr ImU32 kDriven = IM_COL32(20, 150, 160, 255);  // steps a person drove (the wheel)
constexpr ImU32 kHand = IM_COL32(200, 30, 120, 255);    // a hand's pull, and the steps it pulled
// A colour with another alpha.
inline ImU32 with_alpha(ImU32 c, int a) { return (c & 0x00FFFFFF) | (ImU32(a) << 24); }
}  // namespace colors

struct SceneTransform {
  ImVec2 centre;       // screen position of the world origin
  float scale = 40.f;  // pixels per metre
  ImVec2 to_screen(double x, double y) const {
    return ImVec2(centre.x + float(x) * scale, centre.y - float(y) * scale);
  }
  double to_world_x(float sx) const { return (sx - centre.x) / scale; }
  double to_world_y(float sy) const { return (centre.y - sy) / scale; }
};

// The floor shown south of the wall: enough for the assembly just out (the
// near robot past the wall, the far one a rod length beyond) with 0.5 m to
// spare, so that a finished episode's robots are never cut off (3 m here).
double floor_below(const TaskConfig& task);
// Fits the room, its walls and floor_below() of floor beyond the doorway into a rectangle.
SceneTransform fit_scene(const TaskConfig& task, ImVec2 min, ImVec2 max);

// The world the scene can show: the room, its walls and floor_below() of
// floor beyond the doorway (metres).
struct WorldBox {
  double x0, y0, x1, y1;
};
WorldBox scene_extent(const TaskConfig& task);
// The follow view's scale: a robot disc `robot_px` pixels across, or the
// fit's scale where that is larger (the whole room then shows).
float follow_scale(const TaskConfig& task, float fit_scale, float robot_px);
// The follow view's centre (world): `centre` moved as little as keeps `box`
// inside a view of half sizes `half_w` × `half_h` metres with `margin` metres
// to spare (less where the view is too small for that), and never past
// `world`; along an axis where the view holds the whole world, the world's
// middle.
Vec2 follow_centre(Vec2 centre, const WorldBox& box, double half_w, double half_h,
                   const WorldBox& world, double margin);

void draw_room(ImDrawList* dl, const SceneTransform& tf, const TaskConfig& task);
// A robot: disc, two wheels, a heading tick. `fill` false draws an outline only.
void draw_robot(ImDrawList* dl, const SceneTransform& tf, const TaskConfig& task, const Pose2& p,
                ImU32 color, bool fill = true);
void draw_rod(ImDrawList* dl, const SceneTransform& tf, const TaskConfig& task, const Pose2& rod,
              ImU32 color, float thickness = 3.f);
// A finished episode as in the paper's figures: both robots' paths, the rod
// every `rod_every` steps, the start (pale robots) and the end (solid robots).
void draw_episode(ImDrawList* dl, const SceneTransform& tf, const TaskConfig& task,
                  const std::vector<Frame>& frames, int rod_every = 10);
// A replayed episode at `step`: the path travelled so far in full colour,
// the rest of it and the end pale (an outline), the robots at `step` solid.
void draw_replay(ImDrawList* dl, const SceneTransform& tf, const TaskConfig& task,
                 const std::vector<Frame>& frames, int step, int rod_every = 10);
// Another episode's paths, pale and without robots (the original of a branch).
void draw_episode_ghost(ImDrawList* dl, const SceneTransform& tf, const TaskConfig& task,
                        const std::vector<Frame>& frames);
// The steps a hand pulled (`perturbed`, one flag per step): a magenta band
// along both robots' paths over each run of them, the colour the Q plot
// shades them in. Drawn before the paths, so the robots' own colours stay on
// top.
void draw_pulled_steps(ImDrawList* dl, const SceneTransform& tf, const std::vector<Frame>& frames,
                       const std::vector<uint8_t>& perturbed);
// Where bodies touch a wall at one step: a red dot at each contact point and
// an arrow of the wall's push on the body (0.01 m a newton, at most 1.5 m),
// labelled in newtons from 1 N.
void draw_contacts(ImDrawList* dl, const SceneTransform& tf,
                   const std::vector<EpisodeRecord::Touch>& contacts, int step);
// The episode in progress: paths fading towards the past, robots at the last frame.
void draw_live(ImDrawList* dl, const SceneTransform& tf, const TaskConfig& task,
               const std::vector<Frame>& frames, size_t fade_frames = 200);

}  // namespace rodcarry::ui
