# The image server (DESIGN.md): library (also used by the routing benchmark) + executable.
add_library(k10_image_server STATIC src/image_server.cpp src/rate_limiter.cpp
                                    src/tile_plan.cpp)
target_include_directories(k10_image_server PUBLIC include)
target_link_libraries(k10_image_server PUBLIC k10_net k10_model)

add_executable(k10-image-server main.cpp)
target_link_libraries(k10-image-server PRIVATE k10_image_server k10_cli)

# k10-keygen: CURVE key pairs for the server, clients and displays.
add_executable(k10-keygen keygen_main.cpp)
target_link_libraries(k10-keygen PRIVATE k10_net k10_cli)
