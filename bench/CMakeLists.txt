# Benchmarks: every bench/<name>.cpp is its own executable <name> (run them from the source root). Speed
# targets live here, never in the tests. Each links the engine (libh2rat, or h2rat_internal with src/ on its
# include path and the oneDNN define when it measures internals), CLI11, nlohmann-json and Google Benchmark.
find_package(benchmark REQUIRED)
file(GLOB _h2rat_bench_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
foreach(src ${_h2rat_bench_sources})
  get_filename_component(_name ${src} NAME_WE)
  if(_name MATCHES "^sim_" AND NOT TARGET h2rat_simulator)
    continue()  # simulator benchmarks need the simulator (H2RAT_BUILD_SIM)
  endif()
  add_executable(${_name} ${src})
  if(_name MATCHES "^sim_")
    target_link_libraries(${_name} PRIVATE h2rat_simulator)
  endif()
  # A benchmark that measures the engine's parts one by one (it includes an internal header) links the
  # engine's internal archive, h2rat_internal; the others, the simulator's among them, link libh2rat.so.
  file(STRINGS ${src} _internal_includes REGEX "#include \"(api|io|nn|text|vision)/")
  if(_internal_includes)
    target_link_libraries(${_name} PRIVATE h2rat_internal)
  else()
    target_link_libraries(${_name} PRIVATE h2rat)
  endif()
  target_link_libraries(${_name} PRIVATE CLI11::CLI11 benchmark::benchmark nlohmann_json::nlohmann_json
                                         Eigen3::Eigen)
  target_compile_definitions(${_name} PRIVATE H2RAT_SOURCE_DIR="${H2RAT_SOURCE_DIR}")
  h2rat_target_defaults(${_name})
endforeach()
