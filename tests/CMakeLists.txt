add_executable(rodcarry_tests
  test_active_clock.cpp
  test_config.cpp
  test_drive.cpp
  test_env.cpp
  test_geometry.cpp
  test_placement.cpp
  test_presets.cpp
  test_scripted.cpp
  test_vec_env.cpp
  test_world.cpp
  test_evaluator.cpp
  test_files.cpp
  test_starts.cpp
)
target_link_libraries(rodcarry_tests PRIVATE rodcarry_sim GTest::gtest_main)
target_compile_definitions(rodcarry_tests PRIVATE RODCARRY_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

include(GoogleTest)
gtest_discover_tests(rodcarry_tests DISCOVERY_TIMEOUT 60)
if(RODCARRY_WITH_TORCH)
  add_executable(rodcarry_learn_tests
    test_checkpoint.cpp
    test_dqn.cpp
    test_model_file.cpp
    test_replay.cpp
    test_partner.cpp
    test_replay_buffer.cpp
    test_run.cpp
    test_run_dir.cpp
    test_session.cpp
    test_sweep.cpp
    test_trainer.cpp
    test_worker.cpp
  )
  target_link_libraries(rodcarry_learn_tests PRIVATE rodcarry_learn ${TORCH_LIBRARIES} GTest::gtest_main)
  target_compile_definitions(rodcarry_learn_tests PRIVATE RODCARRY_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  gtest_discover_tests(rodcarry_learn_tests DISCOVERY_TIMEOUT 120)
  # The threading tests alone (the app's learner thread, its snapshots and
  # commands; the worker thread), for the ThreadSanitizer build of ./test.sh,
  # which then compiles two test files instead of all of them. Not in `all`:
  # rodcarry_learn_tests holds the same tests.
  add_executable(rodcarry_thread_tests EXCLUDE_FROM_ALL test_session.cpp test_worker.cpp)
  target_link_libraries(rodcarry_thread_tests PRIVATE rodcarry_learn ${TORCH_LIBRARIES} GTest::gtest_main)
  target_compile_definitions(rodcarry_thread_tests PRIVATE RODCARRY_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

  # Google Benchmark of the hot paths (run by hand: build/tests/rodcarry_benchmarks).
  find_package(benchmark REQUIRED)
  add_executable(rodcarry_benchmarks bench_hot_paths.cpp)
  target_link_libraries(rodcarry_benchmarks PRIVATE rodcarry_learn ${TORCH_LIBRARIES} box2d::box2d benchmark::benchmark)
endif()

if(RODCARRY_BUILD_APP)
  add_executable(rodcarry_ui_tests test_render.cpp test_app.cpp test_key_taps.cpp test_wheel.cpp
                 test_readouts.cpp test_video.cpp)
  target_compile_definitions(rodcarry_ui_tests PRIVATE RODCARRY_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_link_libraries(rodcarry_ui_tests PRIVATE rodcarry_ui ${TORCH_LIBRARIES} GTest::gtest_main)
  gtest_discover_tests(rodcarry_ui_tests DISCOVERY_TIMEOUT 60)

  # The command line as a user runs it: exit codes and messages (tests/cli_test.sh).
  add_test(NAME cli COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh $<TARGET_FILE:rodcarry>)
  # The real window under Xvfb, with input (tests/gui_smoke.sh).
  add_test(NAME gui_smoke COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/gui_smoke.sh $<TARGET_FILE:rodcarry>)
  # Alone: beside the CLI test's trainings on a 2-core machine, keystrokes sent
  # with xdotool were lost (docs/app.md).
  set_tests_properties(gui_smoke PROPERTIES RUN_SERIAL TRUE TIMEOUT 300)
  set_tests_properties(cli PROPERTIES TIMEOUT 900)
  # Sweeps: local threads, kill and rerun, and mpirun with three ranks (tests/sweep_test.sh).
  add_test(NAME sweep COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/sweep_test.sh $<TARGET_FILE:rodcarry>)
  set_tests_properties(sweep PROPERTIES TIMEOUT 900)
  # Faults and bad input: full disks, races on one run directory, signals, damaged checkpoints.
  add_test(NAME fault COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/fault_test.sh $<TARGET_FILE:rodcarry>)
  set_tests_properties(fault PROPERTIES TIMEOUT 900)
endif()
