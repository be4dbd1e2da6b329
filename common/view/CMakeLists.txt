# k10_view: what a picture of a model is (camera, --view parsing, frame settings, palette),
# shared by the renderer, the protocol, the display and the POV-Ray export.
add_library(k10_view STATIC src/camera.cpp src/view_parse.cpp src/sample_pass.cpp src/look_parse.cpp
                     src/error_ramp.cpp)
target_include_directories(k10_view PUBLIC include)
target_link_libraries(k10_view PUBLIC k10_model)
