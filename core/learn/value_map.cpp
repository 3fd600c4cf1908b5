#include "core/learn/value_map.h"

#include <Eigen/Core>
#include <chrono>
#include <cmath>
#include <limits>

namespace rodcarry {

std::array<Obs, 2> start_observation(const TaskConfig& task, const InitialCondition& ic) {
  WorldState s;
  const auto c = robot_centres(task, ic.x, ic.y, ic.phi);
  s.robots[0].pose = {c[0].x, c[0].y, ic.theta1};
  s.robots[1].pose = {c[1].x, c[1].y, ic.theta2};
  s.rod.pose = {ic.x, ic.y, ic.phi};
  return {observation(s, 0), observation(s, 1)};
}

ValueMap compute_value_map(ModelPolicy& policy, const TaskConfig& task,
                           const ValueMapRequest& req) {
  const auto t0 = std::chrono::steady_clock::now();
  ValueMap m;
  m.request = req;
  const int n = std::max(2, req.n);
  m.cell = 2 * task.room_half_size / n;
  m.x0 = m.y0 = -task.room_half_size + 0.5 * m.cell;
  // The valid cells' observations, in one batch.
  std::vector<float> obs;
  std::vector<int> cells;
  obs.reserve(size_t(n) * n * 2 * kObsSize);
  for (int iy = 0; iy < n; ++iy)
    for (int ix = 0; ix < n; ++ix) {
      const InitialCondition ic{m.x0 + ix * m.cell, m.y0 + iy * m.cell, req.phi, req.theta1,
                                req.theta2};
      if (check_start(task, ic)) continue;
      const auto o = start_observation(task, ic);
      obs.insert(obs.end(), o[0].begin(), o[0].end());
      obs.insert(obs.end(), o[1].begin(), o[1].end());
      cells.push_back(iy * n + ix);
    }
  Eigen::ArrayXf grid = Eigen::ArrayXf::Constant(n * n, std::numeric_limits<float>::quiet_NaN());
  m.action.assign(size_t(n) * n, 0);
  if (!cells.empty()) {
    std::vector<float> q;
    policy.action_values(obs.data(), int(cells.size()), q);
    const LearnerLayout& layout = policy.layout();
    const size_t stride = size_t(layout.controllers() * layout.actions());
    for (size_t k = 0; k < cells.size(); ++k) {
      const GreedyDecision d = layout.greedy(q.data() + k * stride);
      const std::array<float, 2>& best = d.max_q;
      const std::array<int, 2>& arg = d.robot_actions;
      float v = 0;
      switch (req.kind) {
        case MapKind::Robot1:
          v = best[0];
          break;
        case MapKind::Robot2:
          v = best[1];
          break;
        case MapKind::DeltaQ:
          v = std::abs(best[0] - best[1]);
          break;
        case MapKind::Action:
        case MapKind::Action2:
          v = float(joint_action(arg));
          break;
        case MapKind::None:
          break;
      }
      grid[cells[k]] = v;
      m.action[size_t(cells[k])] = uint8_t(joint_action(arg));
    }
    m.vmin = grid.isNaN().select(Eigen::ArrayXf::Constant(grid.size(), 1e30f), grid).minCoeff();
    m.vmax = grid.isNaN().select(Eigen::ArrayXf::Constant(grid.size(), -1e30f), grid).maxCoeff();
  }
  m.value.assign(grid.data(), grid.data() + grid.size());
  m.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return m;
}

}  // namespace rodcarry
