# Text tests: the tokenizer against the vectors shared with the Python twin, the vocabulary, and the Python
# side itself (parity: both read tokenizer_cases.tsv).
h2rat_add_gtest(NAME text_tokenizer SOURCES test_tokenizer.cpp LABELS parity TIMEOUT 120)
# (one label each: h2rat_add_gtest passes LABELS unescaped to gtest_discover_tests, so a second label would
# be read as a property name.)
h2rat_add_gtest(NAME text_vocabulary SOURCES test_vocabulary.cpp LABELS unit TIMEOUT 60)

add_test(NAME text_python_tokenizer
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_text_py.py
         WORKING_DIRECTORY ${H2RAT_SOURCE_DIR})
set_tests_properties(text_python_tokenizer PROPERTIES LABELS "parity" TIMEOUT 120)
