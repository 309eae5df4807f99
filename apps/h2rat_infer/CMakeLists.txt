# h2rat_infer: the command line on a frame, a clip or a batch of requests (issue 8).
file(GLOB _sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(h2rat_infer ${_sources})
target_link_libraries(h2rat_infer PRIVATE h2rat_encoder_cli h2rat CLI11::CLI11 nlohmann_json::nlohmann_json)
# Where the default model is searched (model_search.cpp): the source tree, then the install prefix.
target_compile_definitions(h2rat_infer PRIVATE H2RAT_SOURCE_DIR="${H2RAT_SOURCE_DIR}"
                                               H2RAT_INSTALL_DATADIR="${CMAKE_INSTALL_FULL_DATADIR}/h2rat")
h2rat_target_defaults(h2rat_infer)
install(TARGETS h2rat_infer RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT Runtime)
