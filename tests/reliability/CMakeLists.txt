# Reliability tests (docs/errors.md): the bad-input rows no other folder covers, one Model shared by 8 threads,
# and determinism across processes (reliability_digest run twice). All unit: a few seconds each; the
# concurrency tests are also what tools/tsan.sh runs under ThreadSanitizer.
find_package(Threads REQUIRED)
set(_rel_libs nlohmann_json::nlohmann_json)
add_executable(reliability_digest digest_main.cpp)
target_link_libraries(reliability_digest PRIVATE h2rat nlohmann_json::nlohmann_json Threads::Threads)
h2rat_target_defaults(reliability_digest)

h2rat_add_gtest(NAME reliability_concurrency SOURCES concurrency_test.cpp LABELS unit
                LIBS ${_rel_libs} Threads::Threads TIMEOUT 300)
target_compile_definitions(reliability_concurrency PRIVATE
                           H2RAT_DIGEST_BINARY="$<TARGET_FILE:reliability_digest>")
add_dependencies(reliability_concurrency reliability_digest)

h2rat_add_gtest(NAME reliability_bad_input INTERNAL SOURCES bad_input_test.cpp LABELS unit
                LIBS ${_rel_libs} TIMEOUT 120)

# h2rat_infer on bad input (the rows tests/infer does not run), on the built binary; nothing is encoded.
if(TARGET h2rat_infer)
  h2rat_add_gtest(NAME reliability_infer_bad_input SOURCES infer_bad_input_test.cpp LABELS unit
                  LIBS ${_rel_libs} TIMEOUT 120)
  target_compile_definitions(reliability_infer_bad_input PRIVATE H2RAT_INFER_BINARY="$<TARGET_FILE:h2rat_infer>")
  add_dependencies(reliability_infer_bad_input h2rat_infer)
endif()
