# src/vision: frame encoders (OpenCV dnn always; oneDNN in onednn/ when H2RAT_WITH_ONEDNN).
file(GLOB _sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
target_sources(h2rat_engine PRIVATE ${_sources})
if(H2RAT_WITH_ONEDNN)
  file(GLOB _onednn_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/onednn/*.cpp)
  target_sources(h2rat_engine PRIVATE ${_onednn_sources})
  target_link_libraries(h2rat_engine PRIVATE h2rat_dnnl)
  target_compile_definitions(h2rat_engine PRIVATE H2RAT_WITH_ONEDNN=1)
  # The Winograd transforms: one unit per ISA, each compiled for it and chosen at run time from the CPU.
  # (Source properties are per directory: TARGET_DIRECTORY puts them where h2rat_engine is made.)
  if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
    set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/onednn/winograd_kernels_avx2.cpp TARGET_DIRECTORY h2rat_engine
                                PROPERTIES COMPILE_OPTIONS "-mavx2;-mfma")
    set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/onednn/winograd_kernels_avx512.cpp TARGET_DIRECTORY h2rat_engine
                                PROPERTIES COMPILE_OPTIONS "-mavx512f;-mavx2;-mfma")
  endif()
  # Our Winograd layers share oneDNN's OpenMP runtime (Debian's libdnnl is built on libgomp), so their threads
  # and oneDNN's are one team. Private to the shared library: users link nothing more.
  find_package(OpenMP REQUIRED COMPONENTS CXX)
  set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/onednn/winograd_conv.cpp TARGET_DIRECTORY h2rat_engine
                              PROPERTIES COMPILE_OPTIONS "${OpenMP_CXX_FLAGS}")
  # Linked by src/CMakeLists.txt into the libraries made of these objects (libh2rat.so, h2rat_internal) only:
  # OpenMP::OpenMP_CXX would compile every unit with -fopenmp (and Eigen would thread).
  set(H2RAT_ENGINE_OPENMP_LIBRARIES ${OpenMP_CXX_LIBRARIES} PARENT_SCOPE)
endif()
