# What several parts share, as layered libraries (docs/architecture.md). Each lists only the
# layers beneath it, so the linker enforces the flow:
#   k10_util  <-  k10_model  <-  k10_view  <-  k10_render
#                     ^              ^
#                 k10_model_writer   k10_net (messages, codec, sockets)
add_subdirectory(util)
add_subdirectory(cli)
add_subdirectory(model)
add_subdirectory(view)
add_subdirectory(render)
add_subdirectory(net)
