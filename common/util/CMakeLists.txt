# k10_util: vectors, threads, logging, timers, files, images, input errors.
add_library(k10_util STATIC src/atomic_file.cpp src/check.cpp src/image_io.cpp src/logging.cpp
                            src/parallel_for.cpp)
target_include_directories(k10_util PUBLIC include)
target_link_libraries(k10_util PUBLIC spdlog::spdlog Threads::Threads PRIVATE PNG::PNG)
