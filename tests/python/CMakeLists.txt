# The Python module (apps/h2rat_python) with pytest and Debian's /usr/bin/python3: its answers against
# h2rat_infer --json on the committed frames (test_parity.py) and its bad input (test_bad_input.py); then the
# module installed by `cmake --install` into a temporary prefix (check_python_install.sh). Parity label: they
# run the VGG16 trunk (third_party_weights/get-vgg16-trunk.sh), like the other trunk tests.
if(NOT TARGET h2rat_python OR NOT TARGET h2rat_infer)
  return()
endif()
set(_h2rat_py_env "PYTHONPATH=$<TARGET_FILE_DIR:h2rat_python>" "H2RAT_INFER=$<TARGET_FILE:h2rat_infer>"
                  "H2RAT_SOURCE_DIR=${H2RAT_SOURCE_DIR}" "PYTHONDONTWRITEBYTECODE=1")
foreach(t parity bad_input)
  add_test(NAME python_${t}
           COMMAND ${H2RAT_PYTHON_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/test_${t}.py
           WORKING_DIRECTORY ${H2RAT_SOURCE_DIR})
  set_tests_properties(python_${t} PROPERTIES LABELS parity TIMEOUT 600 ENVIRONMENT "${_h2rat_py_env}")
endforeach()
add_test(NAME python_install
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check_python_install.sh ${CMAKE_BINARY_DIR} ${H2RAT_SOURCE_DIR}
                 ${H2RAT_PYTHON_EXECUTABLE})
set_tests_properties(python_install PROPERTIES LABELS parity TIMEOUT 600)
