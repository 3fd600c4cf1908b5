add_executable(rodcarry
  main.cpp
  commands.cpp
  cmd_bench.cpp
  cmd_config.cpp
  cmd_ensemble.cpp
  cmd_eval.cpp
  cmd_gui.cpp
  cmd_render.cpp
  cmd_reproduce.cpp
  cmd_sweep.cpp
  cmd_train.cpp
  report_util.cpp
  reproduce/cells.cpp
  reproduce/report.cpp
  sweep_runner.cpp
)
target_include_directories(rodcarry PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(rodcarry PRIVATE rodcarry_learn rodcarry_ui ${TORCH_LIBRARIES} CLI11::CLI11 nlohmann_json::nlohmann_json
  ${CMAKE_DL_LIBS})
# MPI (Open MPI from Debian) is optional: with it `mpirun -np K rodcarry sweep`
# shares a sweep's jobs over the ranks; without it the binary says so.
if(RODCARRY_WITH_MPI)
  target_sources(rodcarry PRIVATE sweep_mpi.cpp)
  target_compile_definitions(rodcarry PRIVATE RODCARRY_WITH_MPI=1)
  target_link_libraries(rodcarry PRIVATE MPI::MPI_CXX)
endif()
