# libFuzzer targets (docs/fuzzing.md), built only with RODCARRY_FUZZ=ON (clang):
# one fuzz_NAME per parser, its corpus in corpus/NAME/. The libraries they
# link are instrumented by the top-level options; LibTorch, Box2D and the
# other system libraries are not (they are Debian's builds).
set(_fuzz_sim config presets pose size progress)
set(_fuzz_learn model_json weights trainer_state run_json sweep)
foreach(name IN LISTS _fuzz_sim _fuzz_learn)
  add_executable(fuzz_${name} fuzz_${name}.cpp)
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  if(name IN_LIST _fuzz_sim)
    target_link_libraries(fuzz_${name} PRIVATE rodcarry_sim)
  else()
    target_link_libraries(fuzz_${name} PRIVATE rodcarry_learn ${TORCH_LIBRARIES})
  endif()
endforeach()
add_executable(fuzz_seeds fuzz_seeds.cpp)
target_link_libraries(fuzz_seeds PRIVATE rodcarry_learn ${TORCH_LIBRARIES})
add_custom_target(fuzz_all DEPENDS fuzz_seeds)
foreach(name IN LISTS _fuzz_sim _fuzz_learn)
  add_dependencies(fuzz_all fuzz_${name})
endforeach()
