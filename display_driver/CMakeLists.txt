# k10-display: GLFW + legacy OpenGL window with a virtual trackball, or --headless orbit output.
# The canvas tiles are pasted into is its own library, so unit tests and the fuzz target of the
# tile paste exercise the very code the display runs.
add_library(k10_display_canvas STATIC frame_canvas.cpp)
target_include_directories(k10_display_canvas PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(k10_display_canvas PUBLIC k10_common)
add_executable(k10-display display_main.cpp display_link.cpp headless_run.cpp window_run.cpp)
target_link_libraries(k10-display PRIVATE k10_display_canvas k10_common cppzmq glfw OpenGL::GL
                      CLI11::CLI11 nlohmann_json::nlohmann_json)
