# libh2rat: the engine a controller links (text, io, nn, api, vision). It never depends on the simulator, and
# only vision/ sees OpenCV. Each concern adds its sources with target_sources() in its own CMakeLists.txt.
add_library(h2rat SHARED)
add_library(h2rat::h2rat ALIAS h2rat)
set_target_properties(h2rat PROPERTIES VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR}
                                       CXX_VISIBILITY_PRESET default)
target_include_directories(h2rat
  PUBLIC $<BUILD_INTERFACE:${H2RAT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(h2rat PUBLIC ${OpenCV_LIBS} PRIVATE Eigen3::Eigen nlohmann_json::nlohmann_json)
target_compile_definitions(h2rat PRIVATE H2RAT_VERSION="${PROJECT_VERSION}"
                                         H2RAT_SOURCE_DIR="${H2RAT_SOURCE_DIR}"
                                         H2RAT_INSTALL_DATADIR="${CMAKE_INSTALL_FULL_DATADIR}/h2rat")
h2rat_target_defaults(h2rat)

foreach(concern text io nn api vision)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${concern}/CMakeLists.txt)
    add_subdirectory(${concern})
  endif()
endforeach()

if(H2RAT_BUILD_SIM AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/sim/CMakeLists.txt)
  add_subdirectory(sim)
endif()
