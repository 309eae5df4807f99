# The engine a controller links (text, io, nn, api, vision). It never depends on the simulator, and only
# vision/ sees OpenCV. Each concern adds its sources to h2rat_engine with target_sources() in its own
# CMakeLists.txt. The sources compile once, into an object library, and two libraries are made of them:
#   h2rat           libh2rat.so: hidden visibility, only what include/h2rat marks H2RAT_API is exported;
#   h2rat_internal  the same objects as a static archive, for the tests and benchmarks that check the
#                   engine's internals (the network against PyTorch, the tokenizer, the oneDNN graph).
#                   Apps never link it: they use the public API through h2rat.
add_library(h2rat_engine OBJECT)
set_target_properties(h2rat_engine PROPERTIES CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
target_include_directories(h2rat_engine
  PUBLIC $<BUILD_INTERFACE:${H2RAT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(h2rat_engine PUBLIC ${OpenCV_LIBS} PRIVATE Eigen3::Eigen nlohmann_json::nlohmann_json)
# The build's paths reach only the two files that use them, so every other object is the same in any
# checkout and a compiler cache shares it.
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/api/names.cpp ${CMAKE_CURRENT_SOURCE_DIR}/vision/trunk_manifest.cpp
  PROPERTIES COMPILE_DEFINITIONS "H2RAT_VERSION=\"${PROJECT_VERSION}\";H2RAT_SOURCE_DIR=\"${H2RAT_SOURCE_DIR}\";H2RAT_INSTALL_DATADIR=\"${CMAKE_INSTALL_FULL_DATADIR}/h2rat\"")
h2rat_target_defaults(h2rat_engine)

foreach(concern text io nn api vision)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${concern}/CMakeLists.txt)
    add_subdirectory(${concern})
  endif()
endforeach()

add_library(h2rat SHARED $<TARGET_OBJECTS:h2rat_engine>)
add_library(h2rat::h2rat ALIAS h2rat)
set_target_properties(h2rat PROPERTIES VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR})
target_include_directories(h2rat
  PUBLIC $<BUILD_INTERFACE:${H2RAT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(h2rat PUBLIC ${OpenCV_LIBS})
h2rat_target_defaults(h2rat)

add_library(h2rat_internal STATIC $<TARGET_OBJECTS:h2rat_engine>)
target_include_directories(h2rat_internal PUBLIC ${H2RAT_SOURCE_DIR}/include ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(h2rat_internal PUBLIC ${OpenCV_LIBS} Eigen3::Eigen nlohmann_json::nlohmann_json)
h2rat_target_defaults(h2rat_internal)

if(H2RAT_WITH_ONEDNN)
  target_link_libraries(h2rat PRIVATE h2rat_dnnl ${H2RAT_ENGINE_OPENMP_LIBRARIES})
  target_link_libraries(h2rat_internal PUBLIC h2rat_dnnl ${H2RAT_ENGINE_OPENMP_LIBRARIES})
  target_compile_definitions(h2rat_internal PUBLIC H2RAT_WITH_ONEDNN=1)
endif()

if(H2RAT_BUILD_SIM AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/sim/CMakeLists.txt)
  add_subdirectory(sim)
endif()
