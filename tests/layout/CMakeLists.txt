# The project's layout rules (docs/architecture.md) on the built library and the source tree.
add_test(NAME layout_engine_sealed
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check_layout.sh ${H2RAT_SOURCE_DIR} $<TARGET_FILE:h2rat>)
set_tests_properties(layout_engine_sealed PROPERTIES LABELS "unit" TIMEOUT 60)
