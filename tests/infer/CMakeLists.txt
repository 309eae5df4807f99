# h2rat_infer on the built binary: bad input and its exit codes (unit: nothing is encoded, so it is fast),
# and real answers on the VGG16 trunk (parity label like the other trunk tests: they need
# third_party_weights/get-vgg16-trunk.sh; four frame encodings in all).
if(TARGET h2rat_infer)
  h2rat_add_gtest(NAME infer_errors SOURCES infer_errors_test.cpp LABELS unit TIMEOUT 120)
  h2rat_add_gtest(NAME infer_answers SOURCES infer_answers_test.cpp LABELS parity LIBS nlohmann_json::nlohmann_json
                  TIMEOUT 300)
  foreach(t infer_errors infer_answers)
    target_compile_definitions(${t} PRIVATE H2RAT_INFER_BINARY="$<TARGET_FILE:h2rat_infer>")
    add_dependencies(${t} h2rat_infer)
  endforeach()
endif()
