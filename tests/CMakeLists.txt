# Generated models for tests and benchmarks, and the tool the command-line tests make them with.
add_library(k10_test_models STATIC tools/test_models.cpp)
target_include_directories(k10_test_models PUBLIC tools)
target_link_libraries(k10_test_models PUBLIC k10_model)
add_executable(k10-make-test-model tools/make_test_model.cpp)
target_link_libraries(k10-make-test-model PRIVATE k10_test_models k10_model_writer k10_cli)

# Unit tests (doctest), one file per concept under unit/, gathered into one runner.
file(GLOB K10_UNIT_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/unit/*.cpp)
add_executable(k10-unit-tests ${K10_UNIT_TESTS})
target_link_libraries(k10-unit-tests PRIVATE k10_test_models k10_preprocess k10_image_server k10_display k10_raytracer k10_render k10_cli
                      k10_net k10_model_writer k10_proto_model doctest::doctest
                      nlohmann_json::nlohmann_json)
target_compile_definitions(k10-unit-tests PRIVATE K10_BIN_DIR="${CMAKE_BINARY_DIR}/bin"
                           K10_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
include(${doctest_DIR}/doctest.cmake)
# A data-gated test case prints K10_TEST_SKIPPED when its data is absent (test_data.hpp).
doctest_discover_tests(k10-unit-tests PROPERTIES SKIP_REGULAR_EXPRESSION "K10_TEST_SKIPPED:")

# Command-line and multi-process tests (real processes), one script per scenario.
file(GLOB K10_CLI_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.sh)
foreach(script ${K10_CLI_TESTS})
  get_filename_component(name ${script} NAME_WE)
  add_test(NAME cli.${name} COMMAND bash ${script} ${CMAKE_BINARY_DIR}/bin)
  # Exit code 77: the script's data or tool is absent here (a real skip, not a pass).
  set_tests_properties(cli.${name} PROPERTIES TIMEOUT 300 SKIP_RETURN_CODE 77)
endforeach()
file(GLOB K10_MP_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/multiprocess/*.sh)
foreach(script ${K10_MP_TESTS})
  get_filename_component(name ${script} NAME_WE)
  add_test(NAME multiprocess.${name} COMMAND bash ${script} ${CMAKE_BINARY_DIR}/bin)
  # 77: the script could not set up what it needs (no root for namespaces, Slurm will not start,
  # no packet capture): a real skip.
  set_tests_properties(multiprocess.${name} PROPERTIES TIMEOUT 300 SKIP_RETURN_CODE 77)
endforeach()

# libFuzzer targets under ASan + UBSan, in a clang sub-build of their own, each run for a bounded
# time (tests/fuzz/run_fuzz.sh; K10_FUZZ_SECONDS per target, 8 by default).
add_test(NAME fuzz.decoders COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/run_fuzz.sh
                                    ${CMAKE_BINARY_DIR}/fuzz)
set_tests_properties(fuzz.decoders PROPERTIES TIMEOUT 900)

if(K10_BUILD_BENCH)
  add_subdirectory(bench)
endif()

# A hostile peer used by tests/multiprocess/hostile_input.sh.
add_executable(k10-net-probe multiprocess/net_probe.cpp)
target_link_libraries(k10-net-probe PRIVATE k10_net)
