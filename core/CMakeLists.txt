# core: the task, learners and metrics. No ImGui, GL or GLFW header is ever
# included here; the UI depends on core, never the reverse.

# core/sim: the task, its starts, evaluation and file formats. Box2D, Eigen and
# the standard library only: no LibTorch.
add_library(rodcarry_sim STATIC
  sim/active_clock.cpp
  sim/assets.cpp
  sim/bench.cpp
  sim/config.cpp
  sim/drive.cpp
  sim/env.cpp
  sim/evaluator.cpp
  sim/files.cpp
  sim/geometry.cpp
  sim/image_size.cpp
  sim/placement.cpp
  sim/partner.cpp
  sim/presets.cpp
  sim/scripted.cpp
  sim/shaping.cpp
  sim/starts.cpp
  sim/stats.cpp
  sim/progress.cpp
  sim/run_dir.cpp
  sim/vec_env.cpp
  sim/world.cpp
)
target_include_directories(rodcarry_sim PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(rodcarry_sim PRIVATE RODCARRY_SOURCE_ASSETS="${PROJECT_SOURCE_DIR}/assets")
target_link_libraries(rodcarry_sim
  PUBLIC Threads::Threads Eigen3::Eigen
  PRIVATE box2d::box2d tomlplusplus::tomlplusplus nlohmann_json::nlohmann_json)

if(NOT RODCARRY_WITH_TORCH)
  return()
endif()

# core/learn: the learners, model files, runs, sweeps and the app's worker
# thread (LibTorch, CPU). Torch is a PRIVATE dependency: its include
# directories do not reach the targets that link this library, so the UI
# cannot include a Torch header even by accident (the build fails). The
# headers the UI reads (session.h, snapshot.h) include none.
add_library(rodcarry_learn STATIC
  learn/checkpoint.cpp
  learn/dqn.cpp
  learn/model_file.cpp
  learn/members.cpp
  learn/model_policy.cpp
  learn/q_network.cpp
  learn/replay_buffer.cpp
  learn/run.cpp
  learn/run_final.cpp
  learn/session.cpp
  learn/snapshot.cpp
  learn/sweep.cpp
  learn/trainer.cpp
  learn/worker.cpp
  learn/value_map.cpp
)
target_link_libraries(rodcarry_learn PUBLIC rodcarry_sim PRIVATE ${TORCH_LIBRARIES} nlohmann_json::nlohmann_json tomlplusplus::tomlplusplus ${CMAKE_DL_LIBS})
