# The reminder generator is a Python tool (tools/reminders); its tests run with Debian's interpreter, which
# has numpy (the `python3` first on PATH may not).
set(_h2rat_py /usr/bin/python3)
add_test(NAME reminders_generate
         COMMAND ${_h2rat_py} ${CMAKE_CURRENT_SOURCE_DIR}/test_generate.py
         WORKING_DIRECTORY ${H2RAT_SOURCE_DIR})
set_tests_properties(reminders_generate PROPERTIES LABELS unit TIMEOUT 300)
