# core: the task, learners and metrics. Links Box2D, LibTorch and the standard
# library only: no ImGui, GL or GLFW header is ever included here.
add_library(rodcarry_core STATIC
  atomic_file.cpp
  bench.cpp
  config.cpp
  drive.cpp
  env.cpp
  evaluator.cpp
  geometry.cpp
  placement.cpp
  presets.cpp
  scripted.cpp
  starts.cpp
  vec_env.cpp
  world.cpp
)
target_include_directories(rodcarry_core PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(rodcarry_core PRIVATE RODCARRY_SOURCE_ASSETS="${PROJECT_SOURCE_DIR}/assets")
target_link_libraries(rodcarry_core
  PUBLIC Threads::Threads
  PRIVATE box2d::box2d tomlplusplus::tomlplusplus nlohmann_json::nlohmann_json)

if(NOT RODCARRY_WITH_TORCH)
  return()
endif()

# The learners: LibTorch (CPU). A separate library so the task itself builds
# and tests without Torch headers in every file.
add_library(rodcarry_learn STATIC
  checkpoint.cpp
  dqn.cpp
  model_policy.cpp
  q_network.cpp
  replay_buffer.cpp
  session.cpp
  shaping.cpp
  trainer.cpp
)
target_link_libraries(rodcarry_learn PUBLIC rodcarry_core ${TORCH_LIBRARIES} PRIVATE nlohmann_json::nlohmann_json)
