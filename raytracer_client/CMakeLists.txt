# raytracer_client: the network client (library k10_raytracer + k10-raytracer) and the
# single-process k10-render, both on the renderer core in common/render.
add_library(k10_raytracer STATIC src/raytracer_client.cpp)
target_include_directories(k10_raytracer PUBLIC include)
target_link_libraries(k10_raytracer PUBLIC k10_net PRIVATE k10_render k10_model)

add_executable(k10-raytracer main.cpp)
target_link_libraries(k10-raytracer PRIVATE k10_raytracer k10_cli)

# k10-render: single-process renderer (same tile function as the network clients).
add_executable(k10-render render_main.cpp)
target_link_libraries(k10-render PRIVATE k10_render k10_model k10_cli
                      nlohmann_json::nlohmann_json)
