# src/io: every .cpp here is part of libh2rat.
file(GLOB _sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
target_sources(h2rat_engine PRIVATE ${_sources})
