# k10_render: the ray tracer core (BVH, span sweep, quartic roots, beams, shading, tiles).
add_library(k10_render STATIC src/ball_bvh.cpp src/beam_scan.cpp src/frame_renderer.cpp
                              src/quartic_root.cpp src/ray_beam.cpp src/ray_tracer.cpp
                              src/shading.cpp src/tile_renderer.cpp)
target_include_directories(k10_render PUBLIC include)
target_link_libraries(k10_render PUBLIC k10_view)
