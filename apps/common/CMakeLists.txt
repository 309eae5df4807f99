# h2rat_app_common: what the apps share, built on libh2rat's public API only (never on engine internals):
#   dataset.h      the dataset layout of docs/dataset-format.md (index, truth, pairs, fp16 feature cache);
#   encoder_cli.h  the trunk flags (--trunk, --backend, --precision, --threads), opening the encoder they ask
#                  for, reading a frame file and the exit code of a failed Status;
#   progress.h     the progress bar of long runs.
# h2rat_dataset and h2rat_encoder_cli are its older names, kept as aliases.
add_library(h2rat_app_common STATIC ${CMAKE_CURRENT_SOURCE_DIR}/dataset.cpp ${CMAKE_CURRENT_SOURCE_DIR}/encoder_cli.cpp)
target_include_directories(h2rat_app_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(h2rat_app_common PUBLIC h2rat CLI11::CLI11 PRIVATE nlohmann_json::nlohmann_json)
h2rat_target_defaults(h2rat_app_common)
add_library(h2rat_dataset ALIAS h2rat_app_common)
add_library(h2rat_encoder_cli ALIAS h2rat_app_common)
