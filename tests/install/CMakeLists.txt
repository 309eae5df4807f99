# The installed package, used the way another project would: cmake --install into a temp prefix, then a
# separate CMake project (consumer/) with find_package(h2rat CONFIG) and a pkg-config build, both run.
# Installs the Runtime and Development components (libh2rat, h2rat_infer, headers, package files); slow label
# (a CMake configure and two small compiles).
add_test(NAME install_consumer
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check_install.sh ${CMAKE_BINARY_DIR} ${H2RAT_SOURCE_DIR})
set_tests_properties(install_consumer PROPERTIES LABELS "slow" TIMEOUT 600)
