# Where robot software lives: the Python module `h2rat` (apps/h2rat_python, Debian's pybind11-dev) and the ROS 1
# node h2rat_ros (apps/h2rat_ros, Debian's roscpp). Each is built when its Debian packages are found
# (tools/install-deps.sh installs them), against the public API only.
#
# Not in the sanitizer builds (H2RAT_SANITIZE, H2RAT_TSAN) unless asked for: the module is loaded into Debian's
# uninstrumented /usr/bin/python3, which an ASan libh2rat cannot run in without LD_PRELOADing the runtime, and
# the node's own code is a thin layer over the Monitor, which the sanitizer builds already test directly.
# Included from the top-level CMakeLists.txt before the apps.
set(_h2rat_sanitized OFF)
if(H2RAT_SANITIZE OR H2RAT_TSAN)
  set(_h2rat_sanitized ON)
endif()

# ---- Python: the module is built for Debian's /usr/bin/python3 (the python3 first on PATH may be another) ----
set(H2RAT_PYTHON_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "The Python interpreter the h2rat module is built for")
if(NOT _h2rat_sanitized OR H2RAT_BUILD_PYTHON)
  if(EXISTS ${H2RAT_PYTHON_EXECUTABLE})
    set(Python_EXECUTABLE ${H2RAT_PYTHON_EXECUTABLE})
  endif()
  find_package(Python 3 QUIET COMPONENTS Interpreter Development.Module)
  if(Python_FOUND)
    find_package(pybind11 2.6 CONFIG QUIET)
  endif()
endif()
set(_h2rat_python_default OFF)
if(pybind11_FOUND AND NOT _h2rat_sanitized)
  set(_h2rat_python_default ON)
endif()
option(H2RAT_BUILD_PYTHON "Build the Python module h2rat (pybind11-dev)" ${_h2rat_python_default})
if(H2RAT_BUILD_PYTHON AND NOT pybind11_FOUND)
  message(FATAL_ERROR "H2RAT_BUILD_PYTHON=ON but pybind11 (pybind11-dev) or Python 3 (python3-dev) was not found")
endif()
# Where `cmake --install` puts the module, relative to the prefix: Debian's own place for /usr (on
# /usr/bin/python3's sys.path, and where a .deb puts Python modules), else the versioned dist-packages Debian's
# python3 reads under /usr/local (any other prefix: add <prefix>/<this> to PYTHONPATH).
if(NOT DEFINED H2RAT_PYTHON_INSTALL_DIR)
  if(CMAKE_INSTALL_PREFIX STREQUAL "/usr")
    set(H2RAT_PYTHON_INSTALL_DIR lib/python3/dist-packages)
  else()
    set(H2RAT_PYTHON_INSTALL_DIR lib/python${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}/dist-packages)
  endif()
endif()

# ---- ROS 1 (Debian's libroscpp-dev, libstd-msgs-dev, libsensor-msgs-dev; rosmaster for the test) --------------
if(NOT _h2rat_sanitized OR H2RAT_BUILD_ROS)
  find_package(roscpp CONFIG QUIET)
  find_package(std_msgs CONFIG QUIET)
  find_package(sensor_msgs CONFIG QUIET)
endif()
set(_h2rat_ros_found OFF)
if(roscpp_FOUND AND std_msgs_FOUND AND sensor_msgs_FOUND)
  set(_h2rat_ros_found ON)
endif()
set(_h2rat_ros_default OFF)
if(_h2rat_ros_found AND NOT _h2rat_sanitized)
  set(_h2rat_ros_default ON)
endif()
option(H2RAT_BUILD_ROS "Build the ROS 1 node h2rat_ros (libroscpp-dev, libsensor-msgs-dev, libstd-msgs-dev)"
       ${_h2rat_ros_default})
if(H2RAT_BUILD_ROS AND NOT _h2rat_ros_found)
  message(FATAL_ERROR "H2RAT_BUILD_ROS=ON but roscpp, std_msgs or sensor_msgs (libroscpp-dev, libstd-msgs-dev, "
                      "libsensor-msgs-dev) was not found")
endif()
