# The reminder generator is a Python tool (tools/reminders); its tests run with Debian's interpreter, which
# has numpy (the `python3` first on PATH may not).
set(_h2rat_py /usr/bin/python3)
add_test(NAME reminders_generate
         COMMAND ${_h2rat_py} ${CMAKE_CURRENT_SOURCE_DIR}/test_generate.py
         WORKING_DIRECTORY ${H2RAT_SOURCE_DIR})
set_tests_properties(reminders_generate PROPERTIES LABELS unit TIMEOUT 300)

add_test(NAME reminders_evaluate
         COMMAND ${_h2rat_py} ${CMAKE_CURRENT_SOURCE_DIR}/test_evaluate.py
         WORKING_DIRECTORY ${H2RAT_SOURCE_DIR})
set_tests_properties(reminders_evaluate PROPERTIES LABELS unit TIMEOUT 300)

# The grammar against the human development set (../shared/reference/dev-reminders.tsv beside the checkout,
# or $H2RAT_DEV_REMINDERS): text-only classifiers trained on generated reminders must still reach 0.85 type
# accuracy. Skipped where the set is not present.
add_test(NAME reminders_dev_type_accuracy
         COMMAND ${_h2rat_py} ${H2RAT_SOURCE_DIR}/tools/reminders/evaluate_on_dev.py
                 --require-type-accuracy 0.85 --skip-if-missing
         WORKING_DIRECTORY ${H2RAT_SOURCE_DIR})
set_tests_properties(reminders_dev_type_accuracy PROPERTIES LABELS slow TIMEOUT 300 SKIP_RETURN_CODE 77)

add_test(NAME reminders_intent_dev
         COMMAND ${_h2rat_py} ${CMAKE_CURRENT_SOURCE_DIR}/test_intent_dev.py
         WORKING_DIRECTORY ${H2RAT_SOURCE_DIR})
set_tests_properties(reminders_intent_dev PROPERTIES LABELS unit TIMEOUT 120)
