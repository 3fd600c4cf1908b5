# ui: Dear ImGui drawing of the task and the plots; depends on core, never the
# reverse. Headless rendering goes through OSMesa with the OpenGL2 backend.
add_library(rodcarry_ui STATIC
  app.cpp
  controls_panel.cpp
  fonts.cpp
  offscreen.cpp
  plot.cpp
  plots_panel.cpp
  readouts.cpp
  q_panel.cpp
  report_figures.cpp
  scene_panel.cpp
  scene_view.cpp
  trajectory_figure.cpp
  value_map_view.cpp
  video.cpp
  window.cpp
)
target_include_directories(rodcarry_ui PUBLIC ${PROJECT_SOURCE_DIR} ${IMGUI_INCLUDE_DIRS} /usr/include/stb)
pkg_check_modules(GLFW REQUIRED glfw3)
target_link_libraries(rodcarry_ui PUBLIC rodcarry_learn ${IMGUI_LIBRARIES} ${GLFW_LIBRARIES} OSMesa)
