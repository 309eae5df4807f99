# h2rat_extract: frames -> cached features (docs/dataset-format.md), with apps/common's dataset and trunk flags.
add_executable(h2rat_extract ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp)
target_link_libraries(h2rat_extract PRIVATE h2rat_app_common h2rat CLI11::CLI11)
h2rat_target_defaults(h2rat_extract)
install(TARGETS h2rat_extract RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
