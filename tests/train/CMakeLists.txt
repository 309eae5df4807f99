# Training and evaluation tools: the metric and dataset code of h2rat_eval/h2rat_extract in C++, the
# Python tools (tools/train), and a tiny end-to-end pipeline on synthetic data (label slow).
h2rat_add_gtest(NAME train_attention_metric SOURCES test_attention_metric.cpp LABELS unit TIMEOUT 60
                LIBS h2rat_eval_metrics h2rat_app_common)

add_test(NAME train_python_tools COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_train_py.py
         WORKING_DIRECTORY ${H2RAT_SOURCE_DIR})
set_tests_properties(train_python_tools PROPERTIES LABELS "unit" TIMEOUT 120)

# Needs the VGG16 trunk (third_party_weights/, fetched by tools/build.sh).
add_test(NAME train_pipeline_synthetic
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/pipeline_test.py --extract $<TARGET_FILE:h2rat_extract>
                 --eval $<TARGET_FILE:h2rat_eval> --work ${CMAKE_CURRENT_BINARY_DIR}/pipeline
         WORKING_DIRECTORY ${H2RAT_SOURCE_DIR})
set_tests_properties(train_pipeline_synthetic PROPERTIES LABELS "slow" TIMEOUT 300)
