# h2rat_ros: the engine as a ROS 1 node (roscpp from Debian; cmake/H2ratRobotStack.cmake decides whether it is
# built). Topics, parameters and the message schema: docs/python-and-ros.md. Its own sensor_msgs/Image reading
# (image_message.cpp) instead of cv_bridge: three encodings, and the node's error messages say what is wrong.
# `cmake --install` installs it (component Ros); the .deb leaves it out, so the package does not pull ROS in.
if(NOT H2RAT_BUILD_ROS)
  return()
endif()
add_executable(h2rat_ros ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp ${CMAKE_CURRENT_SOURCE_DIR}/image_message.cpp)
target_include_directories(h2rat_ros SYSTEM PRIVATE ${roscpp_INCLUDE_DIRS} ${std_msgs_INCLUDE_DIRS}
                                                    ${sensor_msgs_INCLUDE_DIRS})
target_link_libraries(h2rat_ros PRIVATE h2rat h2rat_infer_support h2rat_app_common nlohmann_json::nlohmann_json
                                        ${roscpp_LIBRARIES} ${std_msgs_LIBRARIES} ${sensor_msgs_LIBRARIES})
h2rat_target_defaults(h2rat_ros)
set_property(TARGET h2rat_ros PROPERTY INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")
install(TARGETS h2rat_ros RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT Ros)
