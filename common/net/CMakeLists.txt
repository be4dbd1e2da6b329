# k10_net: the cluster's messages (proto/messages.capnp), their codec and the ZeroMQ sockets,
# and their security (CURVE keys, the ZAP allowlist).
add_library(k10_net STATIC src/endpoint.cpp src/message_codec.cpp src/messaging.cpp src/tile_codec.cpp
                            src/tile_results.cpp src/curve_keys.cpp src/curve_security.cpp)
target_include_directories(k10_net PUBLIC include)
target_link_libraries(k10_net PUBLIC k10_view k10_proto_messages cppzmq PRIVATE PkgConfig::LZ4)
