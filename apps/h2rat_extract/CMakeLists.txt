# h2rat_dataset: the dataset layout of docs/dataset-format.md (index, truth, pairs, fp16 feature cache), shared
# by h2rat_extract, h2rat_eval and tests/train. h2rat_extract: frames -> cached features.
add_library(h2rat_dataset STATIC ${CMAKE_CURRENT_SOURCE_DIR}/dataset.cpp)
target_include_directories(h2rat_dataset PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(h2rat_dataset PUBLIC h2rat PRIVATE nlohmann_json::nlohmann_json)
h2rat_target_defaults(h2rat_dataset)

# h2rat_encoder_cli: the trunk flags, encoder opening and frame reading h2rat_extract and h2rat_eval share.
add_library(h2rat_encoder_cli STATIC ${CMAKE_CURRENT_SOURCE_DIR}/encoder_cli.cpp)
target_include_directories(h2rat_encoder_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(h2rat_encoder_cli PUBLIC h2rat CLI11::CLI11)
h2rat_target_defaults(h2rat_encoder_cli)

add_executable(h2rat_extract ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp)
# src/ for vision/sha256.h: the frame files are hashed with the engine's own SHA-256.
target_include_directories(h2rat_extract PRIVATE ${H2RAT_SOURCE_DIR}/src)
target_link_libraries(h2rat_extract PRIVATE h2rat_encoder_cli h2rat_dataset h2rat CLI11::CLI11)
h2rat_target_defaults(h2rat_extract)
install(TARGETS h2rat_extract RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
