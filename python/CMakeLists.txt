# The Python module: python/rodcarry (the package) over the extension
# python/_rodcarry.cpp (pybind11), another front end over core beside app/.
# Built into build/python/rodcarry, so `PYTHONPATH=build/python` imports it
# (docs/python.md).
set(RODCARRY_PY_OUT ${CMAKE_CURRENT_BINARY_DIR}/rodcarry)

pybind11_add_module(rodcarry_python MODULE NO_EXTRAS _rodcarry.cpp)
set_target_properties(rodcarry_python PROPERTIES OUTPUT_NAME _rodcarry
                                                 LIBRARY_OUTPUT_DIRECTORY ${RODCARRY_PY_OUT})
target_include_directories(rodcarry_python PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(rodcarry_python PRIVATE rodcarry_ui rodcarry_learn ${TORCH_LIBRARIES}
                                              nlohmann_json::nlohmann_json ${CMAKE_DL_LIBS})

# The package's Python files, copied beside the extension on every build.
file(GLOB RODCARRY_PY_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/rodcarry/*.py)
set(RODCARRY_PY_COPIES "")
foreach(f ${RODCARRY_PY_FILES})
  get_filename_component(n ${f} NAME)
  add_custom_command(OUTPUT ${RODCARRY_PY_OUT}/${n}
                     COMMAND ${CMAKE_COMMAND} -E copy ${f} ${RODCARRY_PY_OUT}/${n}
                     DEPENDS ${f})
  list(APPEND RODCARRY_PY_COPIES ${RODCARRY_PY_OUT}/${n})
endforeach()
add_custom_target(rodcarry_python_files ALL DEPENDS ${RODCARRY_PY_COPIES})
add_dependencies(rodcarry_python rodcarry_python_files)

# pytest (python/tests) against the built module and the rodcarry binary.
if(RODCARRY_BUILD_TESTS)
  add_test(NAME python
           COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider
                   ${CMAKE_CURRENT_SOURCE_DIR}/tests)
  set_tests_properties(python PROPERTIES
    TIMEOUT 600
    ENVIRONMENT "PYTHONPATH=${CMAKE_CURRENT_BINARY_DIR};PYTHONDONTWRITEBYTECODE=1;RODCARRY_CLI=$<TARGET_FILE:rodcarry>")
endif()
