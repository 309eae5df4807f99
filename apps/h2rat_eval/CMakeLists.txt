# h2rat_eval: scores a model on a dataset directory (the model card's metrics). The metric code is a small library so
# that tests/train can check it.
add_library(h2rat_eval_metrics STATIC ${CMAKE_CURRENT_SOURCE_DIR}/attention_metric.cpp
                                      ${CMAKE_CURRENT_SOURCE_DIR}/ablation.cpp
                                      ${CMAKE_CURRENT_SOURCE_DIR}/pr_plot.cpp
                                      ${CMAKE_CURRENT_SOURCE_DIR}/figure.cpp)
target_include_directories(h2rat_eval_metrics PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(h2rat_eval_metrics PUBLIC h2rat h2rat_app_common nlohmann_json::nlohmann_json)
h2rat_target_defaults(h2rat_eval_metrics)

add_executable(h2rat_eval ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp)
# progress.h, encoder_cli.h and dataset.h: apps/common (h2rat_app_common).
target_link_libraries(h2rat_eval PRIVATE h2rat_eval_metrics h2rat_app_common h2rat CLI11::CLI11
                      nlohmann_json::nlohmann_json)
# Where tools/train/make_pairs.py is found when a dataset has no pairs.tsv yet ($H2RAT_TOOLS overrides).
target_compile_definitions(h2rat_eval PRIVATE H2RAT_TOOLS_DIR="${H2RAT_SOURCE_DIR}/tools")
h2rat_target_defaults(h2rat_eval)
install(TARGETS h2rat_eval RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
