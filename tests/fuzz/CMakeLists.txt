# libFuzzer targets, built by tests/fuzz/run_fuzz.sh in a sub-build of their own with clang,
# AddressSanitizer and UndefinedBehaviorSanitizer. Only the decoders under test and what they
# need are compiled (picked by file name, wherever the sources live), so the sanitized build
# stays small enough for the CI budget.
cmake_minimum_required(VERSION 3.25)
project(K10Fuzz LANGUAGES C CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
get_filename_component(K10_ROOT ${CMAKE_CURRENT_SOURCE_DIR}/../.. ABSOLUTE)

set(K10_SANITIZE -fsanitize=address,undefined -fno-sanitize-recover=undefined
                 -fno-omit-frame-pointer -gline-tables-only -O1)
add_compile_options(${K10_SANITIZE} -fsanitize=fuzzer-no-link -Wall -Wextra)
add_link_options(-fsanitize=address,undefined)

find_package(Threads REQUIRED)
find_package(spdlog REQUIRED)
find_package(CapnProto REQUIRED)
find_package(cppzmq REQUIRED)
find_package(ZLIB REQUIRED)
find_path(NIFTI_INCLUDE_DIR nifti1_io.h PATH_SUFFIXES nifti REQUIRED)
find_library(NIFTI_IO_LIBRARY niftiio REQUIRED)
find_library(NIFTI_ZNZ_LIBRARY znz REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(XXHASH REQUIRED IMPORTED_TARGET libxxhash)
pkg_check_modules(SODIUM REQUIRED IMPORTED_TARGET libsodium)

# The schemas, compiled as the main build does.
file(GLOB_RECURSE K10_SCHEMA_FILES ${K10_ROOT}/proto/*.capnp)
set(CAPNPC_OUTPUT_DIR ${CMAKE_CURRENT_BINARY_DIR}/k10/proto)
file(MAKE_DIRECTORY ${CAPNPC_OUTPUT_DIR})
set(CAPNPC_SRC_PREFIX ${K10_ROOT}/proto)
capnp_generate_cpp(K10_PROTO_SRCS K10_PROTO_HDRS ${K10_SCHEMA_FILES})
add_library(k10_fuzz_proto STATIC ${K10_PROTO_SRCS})
target_include_directories(k10_fuzz_proto PUBLIC ${CMAKE_CURRENT_BINARY_DIR})
target_link_libraries(k10_fuzz_proto PUBLIC CapnProto::capnp)

# k10_fuzz_sources(VAR NAME...): the sources called NAME.cpp anywhere under common/, preprocess/
# and display_driver/.
function(k10_fuzz_sources var)
  set(found)
  foreach(name ${ARGN})
    file(GLOB_RECURSE hit ${K10_ROOT}/common/${name}.cpp ${K10_ROOT}/preprocess/${name}.cpp
         ${K10_ROOT}/display_driver/${name}.cpp)
    if(NOT hit)
      message(FATAL_ERROR "fuzz: no source ${name}.cpp")
    endif()
    list(APPEND found ${hit})
  endforeach()
  set(${var} ${found} PARENT_SCOPE)
endfunction()
# Every include folder of the tree (public include/ folders and private source folders).
file(GLOB_RECURSE K10_HEADERS ${K10_ROOT}/common/*.hpp ${K10_ROOT}/preprocess/*.hpp
     ${K10_ROOT}/display_driver/*.hpp)
set(K10_INCLUDE_DIRS)
foreach(h ${K10_HEADERS})
  get_filename_component(d ${h} DIRECTORY)
  string(REGEX REPLACE "/include/k10(/.*)?$" "/include" d ${d})
  list(APPEND K10_INCLUDE_DIRS ${d})
endforeach()
list(REMOVE_DUPLICATES K10_INCLUDE_DIRS)

k10_fuzz_sources(K10_FUZZ_CORE model model_reader model_hash model_validation level_edges atomic_file check
                 message_codec camera frame_canvas build_preflight reference_distance sample_pass)
file(GLOB_RECURSE K10_READERS ${K10_ROOT}/preprocess/*volume_reader*.cpp
     ${K10_ROOT}/preprocess/*mesh_reader*.cpp)
add_library(k10_fuzz_core STATIC ${K10_FUZZ_CORE} ${K10_READERS})
target_include_directories(k10_fuzz_core PUBLIC ${K10_INCLUDE_DIRS})
target_compile_definitions(k10_fuzz_core PUBLIC K10_VERSION="fuzz")
target_link_libraries(k10_fuzz_core PUBLIC k10_fuzz_proto spdlog::spdlog cppzmq Threads::Threads
                      ${NIFTI_IO_LIBRARY} ${NIFTI_ZNZ_LIBRARY} ZLIB::ZLIB m
                      PkgConfig::XXHASH PkgConfig::SODIUM)
target_include_directories(k10_fuzz_core PUBLIC ${NIFTI_INCLUDE_DIR})

# k10_fuzz_target(NAME SOURCE [DEFINITIONS...])
function(k10_fuzz_target name source)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE k10_fuzz_core)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  target_compile_definitions(${name} PRIVATE ${ARGN})
endfunction()
k10_fuzz_target(fuzz_message fuzz_message.cpp)
k10_fuzz_target(fuzz_model fuzz_model.cpp)
k10_fuzz_target(fuzz_tile_paste fuzz_tile_paste.cpp)
foreach(ext nrrd nii inr mha)
  k10_fuzz_target(fuzz_volume_${ext} fuzz_reader.cpp K10_FUZZ_EXTENSION=".${ext}"
                  K10_FUZZ_VOLUME=1)
endforeach()
k10_fuzz_target(fuzz_volume_raw fuzz_reader.cpp K10_FUZZ_EXTENSION=".raw" K10_FUZZ_VOLUME=1
                K10_FUZZ_RAW=1)
foreach(ext off ply obj stl)
  k10_fuzz_target(fuzz_mesh_${ext} fuzz_reader.cpp K10_FUZZ_EXTENSION=".${ext}")
endforeach()

# The generator of the committed message and paste seeds (run by hand: make_seeds corpus).
add_executable(make_seeds EXCLUDE_FROM_ALL make_seeds.cpp)
target_link_libraries(make_seeds PRIVATE k10_fuzz_core)
