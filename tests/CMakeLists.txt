# The Python module's tests (pytest, with scipy and numpy as oracles), one ctest test per file.
file(GLOB ROTBLEND_PY_TESTS ${CMAKE_CURRENT_SOURCE_DIR}/python/test_*.py)
foreach(file ${ROTBLEND_PY_TESTS})
  get_filename_component(name ${file} NAME_WE)
  add_test(NAME python.${name}
           COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${file})
  set_tests_properties(python.${name} PROPERTIES LABELS python
                       ENVIRONMENT "ROTBLEND_PYTHON_DIR=${PROJECT_BINARY_DIR}/python;PYTHONDONTWRITEBYTECODE=1")
endforeach()
