# h2rat_app_common: what the apps share, built on libh2rat's public API only (never on engine internals):
#   cli_support.h  what every command line does the same way for the person typing: --help with each
#                  option's default and an example, unknown options named with the nearest known one, paths
#                  that say what is wrong with them;
#   dataset.h      the dataset layout of docs/dataset-format.md (index, truth, pairs, fp16 feature cache);
#   encoder_cli.h  the trunk flags (--trunk, --backend, --precision, --threads), opening the encoder they ask
#                  for, reading a frame file and the exit code of a failed Status;
#   progress.h     the progress bar of long runs.
# Position-independent: the Python module (a shared object) links it through h2rat_infer_support.
add_library(h2rat_app_common STATIC ${CMAKE_CURRENT_SOURCE_DIR}/cli_support.cpp ${CMAKE_CURRENT_SOURCE_DIR}/dataset.cpp
                                    ${CMAKE_CURRENT_SOURCE_DIR}/encoder_cli.cpp)
target_include_directories(h2rat_app_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(h2rat_app_common PUBLIC h2rat CLI11::CLI11 PRIVATE nlohmann_json::nlohmann_json)
set_target_properties(h2rat_app_common PROPERTIES POSITION_INDEPENDENT_CODE ON)
h2rat_target_defaults(h2rat_app_common)
