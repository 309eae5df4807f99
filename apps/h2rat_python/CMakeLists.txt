# The Python module `h2rat` (pybind11 from Debian; cmake/H2ratRobotStack.cmake decides whether it is built).
# Built against the public API (include/h2rat) and h2rat_infer's support library, so `import h2rat` finds the
# model and trunk as h2rat_infer does and returns the same JSON fields. In the build tree it is
# build/apps/h2rat_python/h2rat.cpython-*.so (PYTHONPATH=build/apps/h2rat_python); `cmake --install` puts it
# in <prefix>/${H2RAT_PYTHON_INSTALL_DIR} (component Python, in the .deb).
if(NOT H2RAT_BUILD_PYTHON)
  return()
endif()
# NO_EXTRAS: no LTO and no strip (a plain RelWithDebInfo build, cheap in CI); visibility set below.
pybind11_add_module(h2rat_python MODULE NO_EXTRAS ${CMAKE_CURRENT_SOURCE_DIR}/module.cpp)
set_target_properties(h2rat_python PROPERTIES OUTPUT_NAME h2rat CXX_VISIBILITY_PRESET hidden
                                              VISIBILITY_INLINES_HIDDEN ON)
target_link_libraries(h2rat_python PRIVATE h2rat h2rat_infer_support h2rat_app_common nlohmann_json::nlohmann_json)
h2rat_target_defaults(h2rat_python)

# The installed module finds libh2rat relative to itself: <prefix>/<python dir> -> <prefix>/<libdir>.
file(RELATIVE_PATH _h2rat_py_to_lib /${H2RAT_PYTHON_INSTALL_DIR} /${CMAKE_INSTALL_LIBDIR})
set_property(TARGET h2rat_python PROPERTY INSTALL_RPATH "$ORIGIN/${_h2rat_py_to_lib}")
install(TARGETS h2rat_python LIBRARY DESTINATION ${H2RAT_PYTHON_INSTALL_DIR} COMPONENT Python)
