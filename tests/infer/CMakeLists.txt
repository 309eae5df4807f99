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
  # --help of every tool: defaults and an example (unit: nothing is encoded).
  if(TARGET h2rat_eval AND TARGET h2rat_extract)
    h2rat_add_gtest(NAME tools_help SOURCES tools_help_test.cpp LABELS unit TIMEOUT 120)
    target_compile_definitions(tools_help PRIVATE H2RAT_INFER_BINARY="$<TARGET_FILE:h2rat_infer>"
                                                  H2RAT_EVAL_BINARY="$<TARGET_FILE:h2rat_eval>"
                                                  H2RAT_EXTRACT_BINARY="$<TARGET_FILE:h2rat_extract>")
    add_dependencies(tools_help h2rat_infer h2rat_eval h2rat_extract)
    if(TARGET h2rat_calibrate)  # only in builds with oneDNN
      target_compile_definitions(tools_help PRIVATE H2RAT_CALIBRATE_BINARY="$<TARGET_FILE:h2rat_calibrate>")
      add_dependencies(tools_help h2rat_calibrate)
    endif()
    if(TARGET h2rat_sim AND TARGET h2rat_controller)
      target_compile_definitions(tools_help PRIVATE H2RAT_SIM_BINARY="$<TARGET_FILE:h2rat_sim>"
                                                    H2RAT_CONTROLLER_BINARY="$<TARGET_FILE:h2rat_controller>")
      add_dependencies(tools_help h2rat_sim h2rat_controller)
    endif()
  endif()
  # Simulator frames with their labels through the shipped model (a render and a trunk encoding per case).
  if(TARGET h2rat_sim)
    h2rat_add_gtest(NAME infer_sim SOURCES infer_sim_test.cpp LABELS sim LIBS nlohmann_json::nlohmann_json TIMEOUT 600)
    target_compile_definitions(infer_sim PRIVATE H2RAT_INFER_BINARY="$<TARGET_FILE:h2rat_infer>"
                                                 H2RAT_SIM_BINARY="$<TARGET_FILE:h2rat_sim>")
    add_dependencies(infer_sim h2rat_infer h2rat_sim)
  endif()
endif()
