#pragma once
// The paper's numbers that the reproduction report sets ours beside (its
// tables 2–4 and the appendix's case table), in learner order: homogeneous,
// heterogeneous, centralized.
namespace rodcarry::paper {

constexpr const char* kLearners[3] = {"homogeneous", "heterogeneous", "centralized"};
constexpr double kSuccess[3] = {0.966, 0.955, 0.941};
constexpr const char* kInteractions[3] = {"5.1 M", "5.8 M", "8 M"};
// Success with state noise σ = 0, 0.1, ..., 0.5 (rows) per learner.
constexpr double kNoise[6][3] = {{0.966, 0.955, 0.941}, {0.974, 0.969, 0.933},
                                 {0.926, 0.952, 0.896}, {0.819, 0.867, 0.794},
                                 {0.696, 0.725, 0.670}, {0.546, 0.553, 0.482}};
// Success with action randomness p = 0, 0.1, ..., 0.5.
constexpr double kRandom[6][3] = {{0.966, 0.955, 0.941}, {0.961, 0.969, 0.938},
                                  {0.970, 0.967, 0.924}, {0.952, 0.940, 0.925},
                                  {0.938, 0.919, 0.889}, {0.882, 0.884, 0.832}};
// ΔQ (mean ± std) at the 1 M model version and the final one, homogeneous and heterogeneous.
constexpr const char* kDeltaQ[2][2] = {{"11.72 ± 4.55", "19.39 ± 9.70"},
                                       {"3.77 ± 2.20", "7.83 ± 3.06"}};
constexpr double kDeltaQMean[2][2] = {{11.72, 19.39}, {3.77, 7.83}};
// Per case: time consumed (steps), distance travelled (m), ΔQ (homogeneous, heterogeneous); -1 =
// N/A.
constexpr double kCaseTime[9][3] = {{253, 269, 381}, {233, 285, 230}, {265, 252, 252},
                                    {174, 233, 196}, {178, 186, 177}, {161, 155, 151},
                                    {147, 141, 147}, {147, 199, 237}, {180, -1, -1}};
constexpr double kCaseDistance[9][3] = {
    {25.62, 25.71, 32.13}, {24.42, 27.28, 24.97}, {25.38, 25.62, 26.35},
    {18.93, 22.61, 20.38}, {18.92, 18.91, 19.12}, {15.24, 15.16, 15.22},
    {14.19, 12.94, 14.89}, {15.30, 15.76, 18.35}, {10.88, -1, -1}};
constexpr double kCaseDeltaQ[9][2] = {{3.33, 8.85},  {2.54, 6.82}, {3.01, 9.04},
                                      {3.59, 6.41},  {2.32, 9.86}, {3.34, 8.68},
                                      {5.96, 21.90}, {3.08, 9.79}, {10.11, 15.85}};
constexpr int kCaseSuccesses[3] = {9, 8, 8};

}  // namespace rodcarry::paper
