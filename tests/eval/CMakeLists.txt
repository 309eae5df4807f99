# h2rat_eval's fresh frames (--reminders without a dataset): rendered once per simulator build, never reused
# from another one. A stand-in simulator (fake_simulator.py) writes the committed frames of tests/model, so no
# physics runs; the frames are encoded with the trunk (hence label parity, like the other trunk tests).
add_test(NAME eval_fresh_frames
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_fresh_frames.py $<TARGET_FILE:h2rat_eval>
         WORKING_DIRECTORY ${H2RAT_SOURCE_DIR})
set_tests_properties(eval_fresh_frames PROPERTIES LABELS parity TIMEOUT 600)
