# k10_cli: the command-line contract shared by every K10 executable (runMain).
add_library(k10_cli STATIC src/run_main.cpp)
target_include_directories(k10_cli PUBLIC include)
target_link_libraries(k10_cli PUBLIC k10_util CLI11::CLI11)
target_compile_definitions(k10_cli PRIVATE K10_VERSION="${PROJECT_VERSION}")
