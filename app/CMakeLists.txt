add_executable(rodcarry
  main.cpp
  commands.cpp
  cmd_bench.cpp
  cmd_config.cpp
  cmd_eval.cpp
  cmd_gui.cpp
  cmd_render.cpp
  cmd_reproduce.cpp
  cmd_train.cpp
)
target_include_directories(rodcarry PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(rodcarry PRIVATE rodcarry_learn rodcarry_ui ${TORCH_LIBRARIES} CLI11::CLI11 nlohmann_json::nlohmann_json ${CMAKE_DL_LIBS})
