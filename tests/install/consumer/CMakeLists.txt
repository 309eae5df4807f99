# A controller-like project built against an INSTALLED h2rat (tests/install/check_install.sh):
#   cmake -S tests/install/consumer -B B -DCMAKE_PREFIX_PATH=<prefix>
cmake_minimum_required(VERSION 3.25)
project(h2rat_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
find_package(h2rat 0.1 CONFIG REQUIRED)
add_executable(h2rat_consumer main.cpp)
target_link_libraries(h2rat_consumer PRIVATE h2rat::h2rat)
target_compile_options(h2rat_consumer PRIVATE -Wall -Wextra -Werror)
message(STATUS "h2rat ${h2rat_VERSION} from ${h2rat_DIR}, data in ${H2RAT_DATADIR}")
