# k10_display: the display driver (GLFW + legacy OpenGL window with a virtual trackball, or a
# --headless orbit), fed by the image server; it links the network, not the ray tracer.
add_library(k10_display STATIC src/canvas/frame_canvas.cpp src/link/display_link.cpp
                               src/run/headless_run.cpp src/run/window_run.cpp
                               src/view/level_budget.cpp src/view/trackball.cpp)
target_include_directories(k10_display PUBLIC include)
target_link_libraries(k10_display PUBLIC k10_net k10_view PRIVATE glfw OpenGL::GL
                      nlohmann_json::nlohmann_json)

add_executable(k10-display main.cpp)
target_link_libraries(k10-display PRIVATE k10_display k10_cli)
