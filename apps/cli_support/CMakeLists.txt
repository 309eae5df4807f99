# What every h2rat command line shares about talking to people: help that shows defaults and an example,
# unknown options named with the nearest known one, paths that say what is wrong with them.
add_library(h2rat_cli_support STATIC cli_support.cpp)
target_include_directories(h2rat_cli_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(h2rat_cli_support PUBLIC CLI11::CLI11)
set_target_properties(h2rat_cli_support PROPERTIES POSITION_INDEPENDENT_CODE ON)
h2rat_target_defaults(h2rat_cli_support)
