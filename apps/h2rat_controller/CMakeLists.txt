# apps/h2rat_controller:
#   h2rat_monitor_bench  the Monitor's reminder-to-assessment latency on the real trunk (no simulator needed);
#   h2rat_controller     an example controller: drives the simulated JACO arm through the nominal
#                        kitchen or factory task, feeds the camera frames to an h2rat::Monitor and answers
#                        reminders typed on stdin (or scripted) while the arm keeps moving. Needs the simulator.
add_executable(h2rat_monitor_bench monitor_bench.cpp)
target_link_libraries(h2rat_monitor_bench PRIVATE h2rat h2rat_app_common CLI11::CLI11)
target_compile_definitions(h2rat_monitor_bench PRIVATE H2RAT_SOURCE_DIR="${H2RAT_SOURCE_DIR}")
h2rat_target_defaults(h2rat_monitor_bench)

if(NOT H2RAT_BUILD_SIM OR NOT TARGET h2rat_simulator)
  return()
endif()
add_executable(h2rat_controller main.cpp)
target_link_libraries(h2rat_controller PRIVATE h2rat h2rat_simulator h2rat_app_common CLI11::CLI11)
h2rat_target_defaults(h2rat_controller)
install(TARGETS h2rat_controller RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
