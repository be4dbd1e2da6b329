# k10_model: the multiresolution model in memory, its levels, its hash, and reading MODEL.k10.
# Writing is a separate library (k10_model_writer) that only the preprocess (and tools that
# make test models) link.
add_library(k10_model STATIC src/level_edges.cpp src/level_morph.cpp src/model.cpp src/model_hash.cpp
                             src/model_reader.cpp src/model_validation.cpp src/reference_distance.cpp
                             src/up_axis.cpp)
target_include_directories(k10_model PUBLIC include)
target_link_libraries(k10_model PUBLIC k10_util PRIVATE k10_proto_model PkgConfig::XXHASH PkgConfig::SODIUM
                      ZLIB::ZLIB)

add_library(k10_model_writer STATIC src/model_writer.cpp)
target_link_libraries(k10_model_writer PUBLIC k10_model PRIVATE k10_proto_model ZLIB::ZLIB)
