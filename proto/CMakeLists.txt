# Cap'n Proto schemas, compiled by the build: the model file (k10_proto_model) and the cluster
# protocol (k10_proto_messages), apart so that the preprocess never links the protocol.
set(CAPNPC_OUTPUT_DIR ${CMAKE_CURRENT_BINARY_DIR}/k10/proto)
file(MAKE_DIRECTORY ${CAPNPC_OUTPUT_DIR})
set(CAPNPC_SRC_PREFIX ${CMAKE_CURRENT_SOURCE_DIR})
capnp_generate_cpp(K10_MODEL_SRCS K10_MODEL_HDRS model.capnp)
capnp_generate_cpp(K10_MESSAGES_SRCS K10_MESSAGES_HDRS messages.capnp)
foreach(schema model messages)
  string(TOUPPER ${schema} upper)
  add_library(k10_proto_${schema} STATIC ${K10_${upper}_SRCS})
  target_include_directories(k10_proto_${schema} PUBLIC ${CMAKE_CURRENT_BINARY_DIR})
  target_link_libraries(k10_proto_${schema} PUBLIC CapnProto::capnp)
endforeach()
