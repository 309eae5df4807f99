# Vision tests: SHA-256, the trunk manifest, preprocessing and bad trunks (unit, no trunk needed), and the
# OpenCV dnn encoder on the real trunk plus parity with an independent PyTorch forward (parity: they need
# third_party_weights/get-vgg16-trunk.sh and FAIL, saying so, without it).
set(_vision_libs nlohmann_json::nlohmann_json)
h2rat_add_gtest(NAME vision_sha256 INTERNAL SOURCES sha256_test.cpp LABELS unit TIMEOUT 60)
h2rat_add_gtest(NAME vision_manifest INTERNAL SOURCES manifest_test.cpp LABELS unit LIBS ${_vision_libs} TIMEOUT 60)
h2rat_add_gtest(NAME vision_preprocess INTERNAL SOURCES preprocess_test.cpp LABELS unit TIMEOUT 60)
h2rat_add_gtest(NAME vision_encoder_errors INTERNAL SOURCES encoder_errors_test.cpp LABELS unit LIBS ${_vision_libs}
                TIMEOUT 60)
h2rat_add_gtest(NAME vision_encoder INTERNAL SOURCES encoder_test.cpp LABELS parity TIMEOUT 300)
h2rat_add_gtest(NAME vision_parity INTERNAL SOURCES parity_test.cpp LABELS parity TIMEOUT 300)
if(H2RAT_WITH_ONEDNN)
  # The tests see which backends this libh2rat offers (the library's own define is private).
  target_compile_definitions(vision_encoder_errors PRIVATE H2RAT_WITH_ONEDNN=1)
endif()
# h2rat_infer --dump-features and its exit codes, on the built binary (needs the trunk).
if(TARGET h2rat_infer)
  h2rat_add_gtest(NAME vision_infer_features SOURCES infer_features_test.cpp LABELS parity TIMEOUT 300)
  target_compile_definitions(vision_infer_features PRIVATE H2RAT_INFER_BINARY="$<TARGET_FILE:h2rat_infer>")
  add_dependencies(vision_infer_features h2rat_infer)
endif()
