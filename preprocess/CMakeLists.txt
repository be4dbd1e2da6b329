# k10_preprocess: the offline pipeline (docs/architecture.md), grouped by stage, and the
# k10-preprocess command. It writes the model; it links neither the renderer nor the network.
set(K10_PREPROCESS_SOURCES
  # io
  src/io/input_loader.cpp
  src/io/mesh_reader.cpp
  src/io/mesh_reader_obj.cpp
  src/io/mesh_reader_off.cpp
  src/io/mesh_reader_ply.cpp
  src/io/mesh_reader_stl.cpp
  src/io/synth_shapes.cpp
  src/io/volume_reader.cpp
  src/io/volume_reader_common.cpp
  src/io/volume_reader_inr.cpp
  src/io/volume_reader_meta.cpp
  src/io/volume_reader_nifti.cpp
  src/io/volume_reader_nrrd.cpp
  src/io/volume_reader_raw.cpp
  # voxel
  src/voxel/ball_rasterizer.cpp
  src/voxel/ball_slabs.cpp
  src/voxel/mesh_voxelizer.cpp
  src/voxel/winding_number.cpp
  # skeleton
  src/skeleton/distance_transform.cpp
  src/skeleton/medial_axis.cpp
  src/skeleton/minimal_ball_cover.cpp
  src/skeleton/simple_point.cpp
  src/skeleton/skeleton.cpp
  src/skeleton/topology.cpp
  # graph
  src/graph/hole_loops.cpp
  src/graph/overlap_graph.cpp
  src/graph/spanning_graph.cpp
  # pyramid
  src/pyramid/blend_fit.cpp
  src/pyramid/decimation_pyramid.cpp
  src/pyramid/level_error.cpp
  src/pyramid/level_figures.cpp
  src/pyramid/level_kernel_fit.cpp
  src/pyramid/level_select.cpp
  src/pyramid/nearest_voxel_index.cpp
  src/pyramid/potential_grid.cpp
  src/pyramid/pyramid_builder.cpp
  src/pyramid/reference_surface.cpp
  src/pyramid/relaxation.cpp
  src/pyramid/strength_fit.cpp
  src/pyramid/surface_measures.cpp
  src/pyramid/surface_probes.cpp
  # export
  src/export/blend_field.cpp
  src/export/blend_mesh.cpp
  src/export/error_plot.cpp
  src/export/iso_surface.cpp
  src/export/model_export.cpp
  src/export/pov_export.cpp
  src/export/reference_field.cpp
  src/export/surface_mesh_io.cpp
  # pipeline and the command line
  src/pipeline/build_pipeline.cpp
  src/pipeline/build_preflight.cpp
  src/cli/build_command.cpp
  src/cli/export_command.cpp
  src/cli/info_command.cpp
  src/cli/plot_command.cpp
  src/cli/preprocess_commands.cpp
  src/cli/select_command.cpp
  # support
  src/support/progress.cpp
)
add_library(k10_preprocess STATIC ${K10_PREPROCESS_SOURCES})
target_include_directories(k10_preprocess PUBLIC include)
# nlohmann_json is public: level_figures.hpp returns a JSON array.
target_link_libraries(k10_preprocess PUBLIC k10_model k10_model_writer k10_view k10_cli
                      nlohmann_json::nlohmann_json PRIVATE ZLIB::ZLIB k10_nifti PNG::PNG)

add_executable(k10-preprocess main.cpp)
target_link_libraries(k10-preprocess PRIVATE k10_preprocess)
# The build records which version made a model.
target_compile_definitions(k10_preprocess PRIVATE K10_VERSION="${PROJECT_VERSION}")
