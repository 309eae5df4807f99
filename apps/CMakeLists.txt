# One folder per app (apps/h2rat_infer, apps/h2rat_sim, ...), each with its own CMakeLists.txt.
file(GLOB _h2rat_app_dirs LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(dir ${_h2rat_app_dirs})
  if(IS_DIRECTORY ${dir} AND EXISTS ${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
