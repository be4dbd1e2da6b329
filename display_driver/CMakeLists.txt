# k10-display: GLFW + legacy OpenGL window with a virtual trackball, or --headless orbit output.
add_executable(k10-display display_main.cpp display_link.cpp frame_canvas.cpp headless_run.cpp
                           window_run.cpp)
target_include_directories(k10-display PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(k10-display PRIVATE k10_common cppzmq glfw OpenGL::GL CLI11::CLI11
                      nlohmann_json::nlohmann_json)
