# h2rat_eval's fresh frames (--reminders without a dataset): rendered once per simulator build, never reused
# from another one. A stand-in simulator (fake_simulator.py) writes the committed frames of tests/model, so no
# physics runs; the frames are encoded with the trunk (hence label parity, like the other trunk tests).
add_test(NAME eval_fresh_frames
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_fresh_frames.py $<TARGET_FILE:h2rat_eval>
         WORKING_DIRECTORY ${H2RAT_SOURCE_DIR})
set_tests_properties(eval_fresh_frames PROPERTIES LABELS parity TIMEOUT 600)

# The language ablation (--ablate): its rows checked against plain runs of h2rat_eval with the own and the
# neutral reminders, on the committed frames plus one frame labelled as an intent case.
add_test(NAME eval_ablation
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_ablation.py $<TARGET_FILE:h2rat_eval>
                 $<TARGET_FILE:h2rat_extract>
         WORKING_DIRECTORY ${H2RAT_SOURCE_DIR})
set_tests_properties(eval_ablation PROPERTIES LABELS parity TIMEOUT 900)
