# raytracer_client: the renderer front-ends built on the core in common/ (see DESIGN.md).

# k10-render: single-process renderer (same tile function as the network clients).
add_executable(k10-render render_main.cpp)
target_link_libraries(k10-render PRIVATE k10_common CLI11::CLI11 nlohmann_json::nlohmann_json)

# k10-raytracer: the stateless network client (issue 5).
add_executable(k10-raytracer client_main.cpp model_cache.cpp)
target_link_libraries(k10-raytracer PRIVATE k10_common cppzmq CLI11::CLI11)
