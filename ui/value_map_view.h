#pragma once
// Drawing a value map (core/learn/value_map.h) under the scene, with its
// colour scale (or, for greedy actions, the actions' colours) as a legend.
#include <imgui.h>

#include "core/learn/snapshot.h"
#include "ui/scene_view.h"

namespace rodcarry::ui {

// The colour of a value t in [0, 1] on the map's scale (dark blue → yellow).
ImU32 map_colour(float t, int alpha = 170);
// The map's cells, and its legend with its top-right corner at `legend`.
// Returns the legend's rectangle.
ImVec4 draw_value_map(ImDrawList* dl, const SceneTransform& tf, const ValueMap& map, ImVec2 legend);

}  // namespace rodcarry::ui
