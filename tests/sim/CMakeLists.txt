# Simulator tests: every test_<name>.cpp here is its own executable, labelled sim.
file(GLOB _sim_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
foreach(src ${_sim_tests})
  get_filename_component(_name ${src} NAME_WE)
  h2rat_add_gtest(NAME sim_${_name} SOURCES ${src} LABELS sim LIBS h2rat_simulator TIMEOUT 600)
endforeach()
