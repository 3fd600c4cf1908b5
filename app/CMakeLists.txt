# The program is librodcarry_cli.so; the `rodcarry` executable (launcher.cpp)
# installs the signal handlers and then loads it, so that a SIGINT during
# LibTorch's load is not lost (docs/design.md §6). The library exports only
# rodcarry_cli_main and binds its own symbols to itself.
add_library(rodcarry_cli SHARED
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
target_include_directories(rodcarry_cli PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(rodcarry_cli PRIVATE RODCARRY_VERSION="${PROJECT_VERSION}")
target_link_libraries(rodcarry_cli PRIVATE rodcarry_learn rodcarry_ui ${TORCH_LIBRARIES} CLI11::CLI11 nlohmann_json::nlohmann_json
  ${CMAKE_DL_LIBS})
# MPI (Open MPI from Debian) is optional: with it `mpirun -np K rodcarry sweep`
# shares a sweep's jobs over the ranks; without it the binary says so.
if(RODCARRY_WITH_MPI)
  target_sources(rodcarry_cli PRIVATE sweep_mpi.cpp)
  target_compile_definitions(rodcarry_cli PRIVATE RODCARRY_WITH_MPI=1)
  target_link_libraries(rodcarry_cli PRIVATE MPI::MPI_CXX)
endif()

set_target_properties(rodcarry_cli PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}
                                              CXX_VISIBILITY_PRESET hidden)
target_link_options(rodcarry_cli PRIVATE -Wl,--exclude-libs,ALL -Wl,-Bsymbolic)
add_executable(rodcarry launcher.cpp)
target_link_libraries(rodcarry PRIVATE ${CMAKE_DL_LIBS})
add_dependencies(rodcarry rodcarry_cli)
