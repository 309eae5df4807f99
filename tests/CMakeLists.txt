# Tests, one folder per concern (tests/text, tests/core, tests/vision, tests/sim, ...). Every test carries a
# label: unit, parity, sim or slow (ctest -L unit). Fixtures live beside the tests that read them.
find_package(GTest REQUIRED)
include(GoogleTest)

# h2rat_add_gtest(NAME <target> SOURCES <files...> LABELS <labels...> [LIBS <libs...>] [INTERNAL])
# A test links libh2rat.so and sees only the public headers, as a controller does; INTERNAL tests (the
# network against PyTorch, the tokenizer, the oneDNN graph...) link h2rat_internal, the same objects as a
# static archive, and see src/. An INTERNAL test must not also link something that links libh2rat.so.
function(h2rat_add_gtest)
  cmake_parse_arguments(T "INTERNAL" "NAME;TIMEOUT" "SOURCES;LABELS;LIBS" ${ARGN})
  add_executable(${T_NAME} ${T_SOURCES})
  if(T_INTERNAL)
    target_link_libraries(${T_NAME} PRIVATE h2rat_internal)
  else()
    target_link_libraries(${T_NAME} PRIVATE h2rat)
  endif()
  target_link_libraries(${T_NAME} PRIVATE GTest::gtest GTest::gtest_main ${T_LIBS})
  target_compile_definitions(${T_NAME} PRIVATE H2RAT_SOURCE_DIR="${H2RAT_SOURCE_DIR}"
                                               H2RAT_TEST_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
  h2rat_target_defaults(${T_NAME})
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 300)
  endif()
  # gtest_discover_tests (CMake 3.25) cannot pass a list as one property value ("LABELS sim slow" sets
  # LABELS=sim and loses TIMEOUT), so it gets the first label and a file that ctest reads after the
  # discovered tests (TEST_INCLUDE_FILES) gives them all.
  list(GET T_LABELS 0 _first_label)
  gtest_discover_tests(${T_NAME} PROPERTIES LABELS ${_first_label} TIMEOUT ${T_TIMEOUT}
                       DISCOVERY_TIMEOUT 120 WORKING_DIRECTORY ${H2RAT_SOURCE_DIR})
  list(LENGTH T_LABELS _label_count)
  if(_label_count GREATER 1)
    set(_labels_file ${CMAKE_CURRENT_BINARY_DIR}/${T_NAME}_labels.cmake)
    file(WRITE ${_labels_file} "if(${T_NAME}_TESTS)\n"
         "  set_tests_properties(\${${T_NAME}_TESTS} PROPERTIES LABELS \"${T_LABELS}\")\nendif()\n")
    set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${_labels_file})
  endif()
endfunction()

file(GLOB _h2rat_test_dirs LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(dir ${_h2rat_test_dirs})
  if(IS_DIRECTORY ${dir} AND EXISTS ${dir}/CMakeLists.txt)
    get_filename_component(_name ${dir} NAME)
    if(_name STREQUAL "sim" AND NOT H2RAT_BUILD_SIM)
      continue()
    endif()
    add_subdirectory(${dir})
  endif()
endforeach()
