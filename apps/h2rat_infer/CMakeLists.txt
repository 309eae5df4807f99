# h2rat_infer: the command line on a frame (features dump now; the reminder path of issue 8 joins it).
file(GLOB _sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(h2rat_infer ${_sources})
target_link_libraries(h2rat_infer PRIVATE h2rat CLI11::CLI11)
h2rat_target_defaults(h2rat_infer)
install(TARGETS h2rat_infer RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
