# The offline pipeline (library k10_preprocess) and the k10-preprocess command.
file(GLOB K10_PREPROCESS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
list(REMOVE_ITEM K10_PREPROCESS_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/src/main.cpp)
add_library(k10_preprocess STATIC ${K10_PREPROCESS_SOURCES})
target_include_directories(k10_preprocess PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# nlohmann_json is public: level_figures.hpp returns a JSON array.
target_link_libraries(k10_preprocess PUBLIC k10_common nlohmann_json::nlohmann_json
                      PRIVATE ZLIB::ZLIB k10_nifti PNG::PNG)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/src/main.cpp)
  add_executable(k10-preprocess src/main.cpp)
  target_link_libraries(k10-preprocess PRIVATE k10_preprocess CLI11::CLI11 nlohmann_json::nlohmann_json)
  target_compile_definitions(k10-preprocess PRIVATE K10_VERSION="${PROJECT_VERSION}")
endif()
