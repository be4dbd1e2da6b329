# Benchmarks, run on demand (not part of ctest).

# k10-bench-render: renderer core (prepareLevel, frames at 512^2 and 1024^2).
add_executable(k10-bench-render bench_render.cpp)
target_link_libraries(k10-bench-render PRIVATE k10_render k10_model_writer k10_test_models k10_cli)
add_executable(k10-bench-skeleton bench_skeleton.cpp)
target_link_libraries(k10-bench-skeleton PRIVATE k10_preprocess k10_cli nlohmann_json::nlohmann_json)
target_compile_definitions(k10-bench-skeleton PRIVATE K10_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

add_executable(k10-bench-pyramid bench_pyramid.cpp)
target_link_libraries(k10-bench-pyramid PRIVATE k10_preprocess k10_cli)

# k10-bench-voxelize [K10_DATA]: mesh reading and voxelization of the bunny at 128/256/384.
add_executable(k10-bench-voxelize bench_voxelize.cpp)
target_link_libraries(k10-bench-voxelize PRIVATE k10_preprocess k10_cli)

# k10-bench-tile-routing [--clients N --frames F --transport inproc|ipc|tcp]: image-server routing
# with clients that answer at once (no rendering): tiles/s and ms per frame.
add_executable(k10-bench-tile-routing bench_tile_routing.cpp)
target_link_libraries(k10-bench-tile-routing PRIVATE k10_image_server CLI11::CLI11)
# Benchmarks on real data default to ../shared/data next to the source tree (else set K10_DATA).
foreach(bench k10-bench-pyramid k10-bench-voxelize)
  target_compile_definitions(${bench} PRIVATE K10_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
endforeach()

# k10-bench-tile-codec MODEL [--size WxH --tile N]: LZ4 and zstd on rendered tiles (ratio, bytes
# per frame, codec cost against render time).
add_executable(k10-bench-tile-codec bench_tile_codec.cpp)
target_link_libraries(k10-bench-tile-codec PRIVATE k10_render k10_net k10_cli PkgConfig::LZ4
                      PkgConfig::ZSTD)

# k10-bench-mesh MODEL [--levels 0,5] [--repeats 5]: triangulated blend export (mesh + writers).
add_executable(k10-bench-mesh bench_mesh_export.cpp)
target_link_libraries(k10-bench-mesh PRIVATE k10_preprocess k10_cli)

# k10-bench-surface MODEL [MESH] [--levels 0,5]: surface figures' cost vs the meshing step.
add_executable(k10-bench-surface bench_surface_figures.cpp)
target_link_libraries(k10-bench-surface PRIVATE k10_preprocess k10_cli)

# k10-bench-hud [--size WxH --seconds S --fps F]: the display HUD's cost per frame with its GL work
# counted, drawn directly vs cached in a texture (needs X: tests/bench/bench_hud.sh runs Xvfb).
add_executable(k10-bench-hud bench_hud.cpp)
target_link_libraries(k10-bench-hud PRIVATE k10_display k10_imgui_backends glfw OpenGL::GL
                      CLI11::CLI11)
