# Shared by several parts: math, volumes, the model, logging, threading (and later camera,
# renderer core and messaging helpers).
file(GLOB K10_COMMON_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(k10_common STATIC ${K10_COMMON_SOURCES})
target_include_directories(k10_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(k10_common PUBLIC k10_proto spdlog::spdlog Threads::Threads cppzmq
                      PRIVATE PkgConfig::XXHASH PkgConfig::SODIUM PNG::PNG)
