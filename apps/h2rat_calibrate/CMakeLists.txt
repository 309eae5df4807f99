# h2rat_calibrate: int8 calibration of the oneDNN trunk (writes "<trunk>.int8-calibration.json").
# It drives the oneDNN graph inside libh2rat, so it exists only in builds with that backend.
if(NOT H2RAT_WITH_ONEDNN)
  return()
endif()
add_executable(h2rat_calibrate main.cpp)
# h2rat_app_common (apps/common) reads a dataset's index for --dataset.
target_link_libraries(h2rat_calibrate PRIVATE h2rat_app_common h2rat CLI11::CLI11)
h2rat_target_defaults(h2rat_calibrate)
install(TARGETS h2rat_calibrate RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
