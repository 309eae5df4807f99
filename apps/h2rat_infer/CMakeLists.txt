# h2rat_infer: the command line on a frame, a clip or a batch of requests.
# h2rat_infer_support: what h2rat_infer shares with the Python module (apps/h2rat_python) and the ROS node
# (apps/h2rat_ros), so all three find the default model and answer the same way: the model search
# (model_search.h), the report (report.h: --json and the text), the overlay picture (overlay.h), the warnings
# about frames (frame_checks.h) and the entity labels (labels_input.h: --labels).
set(_support model_search.cpp report.cpp overlay.cpp frame_checks.cpp labels_input.cpp)
list(TRANSFORM _support PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/)
add_library(h2rat_infer_support STATIC ${_support})
target_include_directories(h2rat_infer_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(h2rat_infer_support PUBLIC h2rat nlohmann_json::nlohmann_json PRIVATE h2rat_app_common)
# Where the default model is searched (model_search.cpp): the source tree, then the install prefix.
target_compile_definitions(h2rat_infer_support PRIVATE H2RAT_SOURCE_DIR="${H2RAT_SOURCE_DIR}"
                                                       H2RAT_INSTALL_DATADIR="${CMAKE_INSTALL_FULL_DATADIR}/h2rat")
h2rat_target_defaults(h2rat_infer_support)

file(GLOB _sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(REMOVE_ITEM _sources ${_support})
add_executable(h2rat_infer ${_sources})
target_link_libraries(h2rat_infer PRIVATE h2rat_infer_support h2rat_app_common h2rat CLI11::CLI11
                                          nlohmann_json::nlohmann_json)
# commit.h: the commit --version names, rewritten at each build only when it changed.
add_custom_target(h2rat_infer_commit
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${H2RAT_SOURCE_DIR} -DOUT=${CMAKE_CURRENT_BINARY_DIR}/commit.h
          -P ${H2RAT_SOURCE_DIR}/cmake/H2ratGitCommit.cmake
  BYPRODUCTS ${CMAKE_CURRENT_BINARY_DIR}/commit.h
  COMMENT "h2rat_infer: commit for --version" VERBATIM)
add_dependencies(h2rat_infer h2rat_infer_commit)
target_include_directories(h2rat_infer PRIVATE ${CMAKE_CURRENT_BINARY_DIR})
h2rat_target_defaults(h2rat_infer)
install(TARGETS h2rat_infer RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT Runtime)
