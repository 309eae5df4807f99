# h2rat::Monitor: right frame, no torn frames, bounded memory under a flood, clean shutdown. Uses a test
# encoder (features computed from the pixels, no trunk) so it is fast and runs under ThreadSanitizer
# (-DH2RAT_TSAN=ON) in seconds.
h2rat_add_gtest(NAME monitor_test SOURCES monitor_test.cpp LABELS unit TIMEOUT 120)

# The example controller end to end (needs the simulator and the VGG16 trunk): the simulated arm does the
# kitchen task while scripted reminders are answered through a Monitor. About 30 s on a loaded 2-core machine.
if(TARGET h2rat_controller)
  add_test(NAME controller_script
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check_controller.sh $<TARGET_FILE:h2rat_controller>
                   ${H2RAT_SOURCE_DIR})
  set_tests_properties(controller_script PROPERTIES LABELS "sim" TIMEOUT 600)
endif()
