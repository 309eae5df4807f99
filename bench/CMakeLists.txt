# Benchmarks: every bench/<name>.cpp is its own executable <name> (run them from the source root). Speed
# targets live here, never in the tests. Each links h2rat_internal (the engine as a static archive), CLI11, nlohmann-json and Google Benchmark (use
# what you need) and sees src/ (internal headers) and, with oneDNN, the backend define (h2rat_internal's).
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
  # Benchmarks measure the engine's parts one by one, so they link its internal archive (h2rat_internal).
  target_link_libraries(${_name} PRIVATE h2rat_internal CLI11::CLI11 benchmark::benchmark
                                         nlohmann_json::nlohmann_json Eigen3::Eigen)
  target_compile_definitions(${_name} PRIVATE H2RAT_SOURCE_DIR="${H2RAT_SOURCE_DIR}")
  h2rat_target_defaults(${_name})
endforeach()
