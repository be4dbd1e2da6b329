# k10_display: the display driver (GLFW + legacy OpenGL window with a virtual trackball and a
# Dear ImGui HUD, or a --headless orbit), fed by the image server; it links the network, not the
# ray tracer.

# Dear ImGui's GLFW and OpenGL 2 backends ship as sources with Debian's libimgui-dev: built from
# the installed package, not copied here.
set(K10_IMGUI_BACKENDS /usr/share/doc/libimgui-dev/examples/backends)
add_library(k10_imgui_backends STATIC ${K10_IMGUI_BACKENDS}/imgui_impl_glfw.cpp
                                      ${K10_IMGUI_BACKENDS}/imgui_impl_opengl2.cpp)
target_include_directories(k10_imgui_backends SYSTEM PUBLIC /usr/include/imgui/backends)
target_link_libraries(k10_imgui_backends PUBLIC PkgConfig::IMGUI glfw OpenGL::GL)
target_compile_options(k10_imgui_backends PRIVATE -w) # not our code

add_library(k10_display STATIC src/canvas/frame_canvas.cpp src/hud/hud.cpp src/hud/overlay_texture.cpp
                               src/link/display_link.cpp src/record/video_recorder.cpp
                               src/run/headless_run.cpp src/run/orbit_log.cpp
                               src/run/window_run.cpp src/view/level_budget.cpp
                               src/view/trackball.cpp)
target_include_directories(k10_display PUBLIC include)
target_link_libraries(k10_display PUBLIC k10_net k10_view PRIVATE glfw OpenGL::GL
                      k10_imgui_backends nlohmann_json::nlohmann_json)

add_executable(k10-display main.cpp)
target_link_libraries(k10-display PRIVATE k10_display k10_cli)
