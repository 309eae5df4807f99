# h2rat_ros on a real ROS 1 graph on loopback (rosmaster --core on a free 127.0.0.1 port, the node, a rospy
# client): answers against h2rat_infer --json, malformed images, no process left behind. pytest with Debian's
# /usr/bin/python3 (python3-rospy, python3-rosmaster); parity label: the node runs the VGG16 trunk.
if(NOT TARGET h2rat_ros OR NOT TARGET h2rat_infer)
  return()
endif()
add_test(NAME ros_node
         COMMAND ${H2RAT_PYTHON_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/test_ros_node.py
         WORKING_DIRECTORY ${H2RAT_SOURCE_DIR})
set_tests_properties(ros_node PROPERTIES LABELS parity TIMEOUT 900
  ENVIRONMENT "H2RAT_ROS=$<TARGET_FILE:h2rat_ros>;H2RAT_INFER=$<TARGET_FILE:h2rat_infer>;H2RAT_SOURCE_DIR=${H2RAT_SOURCE_DIR};PYTHONDONTWRITEBYTECODE=1")
