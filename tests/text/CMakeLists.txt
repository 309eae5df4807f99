# Text tests: the tokenizer against the vectors shared with the Python twin, the vocabulary, and the Python
# side itself (parity: both read tokenizer_cases.tsv).
h2rat_add_gtest(NAME text_tokenizer INTERNAL SOURCES test_tokenizer.cpp LABELS parity TIMEOUT 120)
h2rat_add_gtest(NAME text_vocabulary INTERNAL SOURCES test_vocabulary.cpp LABELS unit TIMEOUT 60)

# The C++ tokenizer as a filter (hex in, hex tokens out) for the Python side's differential test.
add_executable(text_tokenize_cli tokenize_cli.cpp)
target_link_libraries(text_tokenize_cli PRIVATE h2rat_internal)
h2rat_target_defaults(text_tokenize_cli)

add_test(NAME text_python_tokenizer
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_text_py.py --cli $<TARGET_FILE:text_tokenize_cli>
         WORKING_DIRECTORY ${H2RAT_SOURCE_DIR})
set_tests_properties(text_python_tokenizer PROPERTIES LABELS "parity" TIMEOUT 120)
