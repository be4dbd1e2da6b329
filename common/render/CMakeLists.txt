# k10_render: the ray tracer core (BVH, span sweep, quartic roots, beams, shading, tiles).
add_library(k10_render STATIC src/ball_bvh.cpp src/beam_scan.cpp src/frame_renderer.cpp
                              src/kernel_sums.cpp src/quartic_root.cpp src/ray_beam.cpp src/ray_tracer.cpp
                              src/shading.cpp src/tile_renderer.cpp)
target_include_directories(k10_render PUBLIC include)
target_link_libraries(k10_render PUBLIC k10_view)
# The AVX-512 target enables FMA: no contraction, so the packed sums round like the scalar ones.
set_source_files_properties(src/kernel_sums.cpp PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
