# The Python sources read by pyflakes (Debian's python3-pyflakes): no unused or undefined name.
add_test(NAME lint.pyflakes COMMAND ${Python3_EXECUTABLE} -m pyflakes addon tests scripts native/bench native/python
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(lint.pyflakes PROPERTIES LABELS lint)
# ruff by pyproject.toml's rules, and every C++ source as clang-format formats it by .clang-format,
# with the versions scripts/lint-tools.sh pins (scripts/bootstrap.sh installs them).
set(ROTBLEND_LINT_DIR "$ENV{ROTBLEND_LINT_DIR}" CACHE PATH "The venv of the lint's pinned tools (scripts/lint-tools.sh)")
if(NOT ROTBLEND_LINT_DIR)
  set(ROTBLEND_LINT_DIR /var/cache/rotblend-lint)
endif()
if(EXISTS ${ROTBLEND_LINT_DIR}/bin/ruff AND EXISTS ${ROTBLEND_LINT_DIR}/bin/clang-format)
  add_test(NAME lint.ruff COMMAND ${ROTBLEND_LINT_DIR}/bin/ruff check --no-cache --quiet addon tests scripts native/bench
           native/python WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  file(GLOB_RECURSE ROTBLEND_CXX_SOURCES CONFIGURE_DEPENDS RELATIVE ${PROJECT_SOURCE_DIR}
       ${PROJECT_SOURCE_DIR}/native/*.cpp ${PROJECT_SOURCE_DIR}/native/*.hpp)
  add_test(NAME lint.clang_format COMMAND ${ROTBLEND_LINT_DIR}/bin/clang-format --dry-run -Werror ${ROTBLEND_CXX_SOURCES}
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(lint.ruff lint.clang_format PROPERTIES LABELS lint)
else()
  message(STATUS "rotblend: no ruff and clang-format in ${ROTBLEND_LINT_DIR} (scripts/lint-tools.sh installs them): "
          "the tests lint.ruff and lint.clang_format are left out")
endif()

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
