# Simulator tests: every test_<name>.cpp here is its own executable, labelled sim.
file(GLOB _sim_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
foreach(src ${_sim_tests})
  get_filename_component(_name ${src} NAME_WE)
  # test_<name>_slow.cpp: also labelled slow (over ~20 s; ctest -LE slow skips them).
  if(_name MATCHES "_slow$")
    set(_labels sim slow)
  else()
    set(_labels sim)
  endif()
  h2rat_add_gtest(NAME sim_${_name} SOURCES ${src} LABELS ${_labels} LIBS h2rat_simulator TIMEOUT 600)
endforeach()

# `h2rat_sim generate` end to end (layout, one vs two workers, resume, bad arguments): a Python driver run
# with Debian's interpreter.
add_test(NAME sim_generate
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_generate.py $<TARGET_FILE:h2rat_sim>
         WORKING_DIRECTORY ${H2RAT_SOURCE_DIR})
set_tests_properties(sim_generate PROPERTIES LABELS sim TIMEOUT 600)

# `h2rat_sim generate --with-intent`: one frame, one sample per candidate the robot is not going for; the
# pairs' reminders (tools/reminders/intent.py) name the intended candidate in at least 90 % of them.
add_test(NAME sim_intent_dataset
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_intent_dataset.py $<TARGET_FILE:h2rat_sim>
         WORKING_DIRECTORY ${H2RAT_SOURCE_DIR})
set_tests_properties(sim_intent_dataset PROPERTIES LABELS sim TIMEOUT 1200)

# `h2rat_sim avoid --intent-episodes` without a model (about 15 s of CPU: slow): intent episodes reported
# apart, bad arguments refused; the reminders it takes for them (tools/reminders/intent.py --dir) name the
# intended candidate, the same whatever files lie beside them.
add_test(NAME sim_avoid_intent_cli
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_avoid_intent_cli.py $<TARGET_FILE:h2rat_sim>
         WORKING_DIRECTORY ${H2RAT_SOURCE_DIR})
set_tests_properties(sim_avoid_intent_cli PROPERTIES LABELS "sim;slow" TIMEOUT 600)
