target_sources(h2rat PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/names.cpp)
