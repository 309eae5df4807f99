# libFuzzer targets for h2rat, a project of its own (not part of the main gcc build): configure it with
# clang, e.g. through fuzz/build-and-run.sh. The engine sources are compiled directly from ../src with the
# fuzzer's coverage instrumentation and ASan+UBSan.
cmake_minimum_required(VERSION 3.25)
project(h2rat_fuzz LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "fuzz/ needs clang (libFuzzer): cmake -DCMAKE_CXX_COMPILER=clang++-14 ...")
endif()
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()

get_filename_component(H2RAT_ROOT ${CMAKE_CURRENT_SOURCE_DIR}/.. ABSOLUTE)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.10 REQUIRED)
# Only for compiling api/ files that mention OpenCV types (h2rat/monitor.h); the targets never call into OpenCV,
# and objects they do not reference are not linked from the static libraries.
find_package(OpenCV 4 REQUIRED COMPONENTS core)

set(_sanitize -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
add_compile_options(-Wall -Wextra ${_sanitize})
add_link_options(${_sanitize})

# Engine sources compiled with -fsanitize=fuzzer-no-link, so libFuzzer sees coverage inside them too. One
# library per concern, so that a target builds only what it exercises (vision/ with OpenCV is never needed).
function(h2rat_fuzz_library name)
  file(GLOB _sources CONFIGURE_DEPENDS ${ARGN})
  add_library(${name} STATIC ${_sources})
  target_include_directories(${name} PUBLIC ${H2RAT_ROOT}/include ${H2RAT_ROOT}/src)
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer-no-link)
  target_compile_definitions(${name} PRIVATE H2RAT_VERSION="fuzz" H2RAT_SOURCE_DIR="${H2RAT_ROOT}"
                                             H2RAT_INSTALL_DATADIR="/nonexistent")
  target_link_libraries(${name} PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json)
endfunction()
h2rat_fuzz_library(h2rat_fuzz_text ${H2RAT_ROOT}/src/text/*.cpp)
h2rat_fuzz_library(h2rat_fuzz_io ${H2RAT_ROOT}/src/io/*.cpp)
h2rat_fuzz_library(h2rat_fuzz_model ${H2RAT_ROOT}/src/nn/*.cpp ${H2RAT_ROOT}/src/api/*.cpp)
target_link_libraries(h2rat_fuzz_model PUBLIC h2rat_fuzz_io h2rat_fuzz_text)
target_include_directories(h2rat_fuzz_model SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})

# fuzz_<name>.cpp -> executable fuzz_<name>, linked with the libraries it exercises.
set(_libs_tokenizer h2rat_fuzz_text)
set(_libs_safetensors h2rat_fuzz_io)
set(_libs_model_loader h2rat_fuzz_model)
file(GLOB _targets CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_*.cpp)
foreach(src ${_targets})
  get_filename_component(name ${src} NAME_WE)
  string(REGEX REPLACE "^fuzz_" "" short ${name})
  if(NOT DEFINED _libs_${short})
    message(FATAL_ERROR "fuzz/CMakeLists.txt: say which libraries ${name} needs (_libs_${short})")
  endif()
  add_executable(${name} ${src})
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_libraries(${name} PRIVATE ${_libs_${short}})
endforeach()
