# k10_net: the cluster's messages (proto/messages.capnp), their codec and the ZeroMQ sockets.
add_library(k10_net STATIC src/endpoint.cpp src/message_codec.cpp src/messaging.cpp src/tile_codec.cpp
                            src/tile_results.cpp)
target_include_directories(k10_net PUBLIC include)
target_link_libraries(k10_net PUBLIC k10_view k10_proto_messages cppzmq PRIVATE PkgConfig::LZ4)
