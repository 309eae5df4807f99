# src/vision: frame encoders (OpenCV dnn always; oneDNN in onednn/ when H2RAT_WITH_ONEDNN).
file(GLOB _sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
target_sources(h2rat PRIVATE ${_sources})
if(H2RAT_WITH_ONEDNN)
  file(GLOB _onednn_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/onednn/*.cpp)
  target_sources(h2rat PRIVATE ${_onednn_sources})
  target_link_libraries(h2rat PRIVATE h2rat_dnnl)
  target_compile_definitions(h2rat PRIVATE H2RAT_WITH_ONEDNN=1)
endif()
