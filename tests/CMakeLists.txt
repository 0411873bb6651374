# The Python sources read by pyflakes (Debian's python3-pyflakes): no unused or undefined name.
add_test(NAME lint.pyflakes COMMAND ${Python3_EXECUTABLE} -m pyflakes addon tests scripts native/bench native/python
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(lint.pyflakes PROPERTIES LABELS lint)

# The Python module's tests (pytest, with scipy and numpy as oracles), one ctest test per file.
file(GLOB ROTBLEND_PY_TESTS ${CMAKE_CURRENT_SOURCE_DIR}/python/test_*.py)
foreach(file ${ROTBLEND_PY_TESTS})
  get_filename_component(name ${file} NAME_WE)
  add_test(NAME python.${name}
           COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${file})
  set_tests_properties(python.${name} PROPERTIES LABELS python
                       ENVIRONMENT "ROTBLEND_PYTHON_DIR=${PROJECT_BINARY_DIR}/python;PYTHONDONTWRITEBYTECODE=1")
endforeach()

# The add-on's tests, in real headless Blender (no mock of bpy), one ctest test per file.
if(ROTBLEND_BLENDER_MODULE)
  file(GLOB ROTBLEND_BLENDER_TESTS ${CMAKE_CURRENT_SOURCE_DIR}/blender/test_*.py)
  foreach(file ${ROTBLEND_BLENDER_TESTS})
    get_filename_component(name ${file} NAME_WE)
    add_test(NAME blender.${name}
             COMMAND ${ROTBLEND_RUN_BLENDER} --python-exit-code 1
                     --python ${CMAKE_CURRENT_SOURCE_DIR}/blender/run_pytest.py -- ${file})
    set_tests_properties(blender.${name} PROPERTIES LABELS blender
                         ENVIRONMENT "ROTBLEND_ADDON_DIR=${ROTBLEND_ADDON_DIR};PYTHONDONTWRITEBYTECODE=1")
  endforeach()
endif()

# The command line and the installable zips, each in fresh Blender processes.
if(ROTBLEND_BLENDER_MODULE)
  file(GLOB ROTBLEND_CLI_TESTS ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_*.py)
  foreach(file ${ROTBLEND_CLI_TESTS})
    get_filename_component(name ${file} NAME_WE)
    add_test(NAME cli.${name} COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${file})
    set_tests_properties(cli.${name} PROPERTIES LABELS cli
                         ENVIRONMENT "ROTBLEND_ADDON_DIR=${ROTBLEND_ADDON_DIR};PYTHONDONTWRITEBYTECODE=1")
  endforeach()
endif()

# The panels, drawn by Blender's real UI under Xvfb (software OpenGL).
find_program(ROTBLEND_XVFB_RUN xvfb-run)
if(ROTBLEND_BLENDER_MODULE AND ROTBLEND_XVFB_RUN)
  add_test(NAME gui.panels COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/gui/run.sh ${ROTBLEND_BLENDER}
                                   ${CMAKE_CURRENT_BINARY_DIR}/panels.png)
  set_tests_properties(gui.panels PROPERTIES LABELS gui ENVIRONMENT "ROTBLEND_ADDON_DIR=${ROTBLEND_ADDON_DIR}")
endif()
