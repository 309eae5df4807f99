cmake_minimum_required(VERSION 3.25)
project(h2rat VERSION 0.1.0 DESCRIPTION "Human-to-robot attention transfer inference" LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()
list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)

option(H2RAT_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(H2RAT_TSAN "Build with ThreadSanitizer (concurrency tests)" OFF)
option(H2RAT_BUILD_SIM "Build the simulator (Bullet, urdfdom, assimp, OSMesa)" ON)
option(H2RAT_BUILD_TESTS "Build the tests" ON)
option(H2RAT_BUILD_BENCH "Build the benchmarks (Google Benchmark)" ON)
option(H2RAT_NATIVE "Compile for this machine's CPU (-march=native)" OFF)

include(GNUInstallDirs)
include(H2ratWarnings)

# ---- engine dependencies (text, nn, io need only Eigen and nlohmann-json; vision adds OpenCV) ------------
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs videoio dnn)
# Debian's dnnl-config.cmake insists on OpenCL headers (its GPU runtime); we need only the CPU library.
find_path(DNNL_INCLUDE_DIR oneapi/dnnl/dnnl.hpp)
find_library(DNNL_LIBRARY dnnl)
if(DNNL_INCLUDE_DIR AND DNNL_LIBRARY)
  set(dnnl_FOUND TRUE)
  add_library(h2rat_dnnl INTERFACE IMPORTED)
  target_include_directories(h2rat_dnnl INTERFACE ${DNNL_INCLUDE_DIR})
  target_link_libraries(h2rat_dnnl INTERFACE ${DNNL_LIBRARY})
endif()
if(dnnl_FOUND)
  set(_h2rat_onednn_default ON)
else()
  set(_h2rat_onednn_default OFF)
endif()
option(H2RAT_WITH_ONEDNN "Build the oneDNN trunk backend (libdnnl-dev)" ${_h2rat_onednn_default})
if(H2RAT_WITH_ONEDNN AND NOT dnnl_FOUND)
  message(FATAL_ERROR "H2RAT_WITH_ONEDNN=ON but oneDNN (libdnnl-dev) was not found")
endif()
find_package(CLI11 CONFIG REQUIRED)
# The Python module and the ROS 1 node: H2RAT_BUILD_PYTHON, H2RAT_BUILD_ROS (cmake/H2ratRobotStack.cmake).
include(H2ratRobotStack)

set(H2RAT_SOURCE_DIR ${CMAKE_CURRENT_SOURCE_DIR})

add_subdirectory(src)
add_subdirectory(apps)
# Install rules, the CMake package h2rat::h2rat, pkg-config and CPack (.deb): cmake/H2ratInstall.cmake.
include(H2ratInstall)

if(H2RAT_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(H2RAT_BUILD_BENCH AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/bench/CMakeLists.txt)
  add_subdirectory(bench)
endif()

message(STATUS "h2rat ${PROJECT_VERSION}: sim=${H2RAT_BUILD_SIM} onednn=${H2RAT_WITH_ONEDNN} "
               "sanitize=${H2RAT_SANITIZE} tests=${H2RAT_BUILD_TESTS} python=${H2RAT_BUILD_PYTHON} ros=${H2RAT_BUILD_ROS}")
