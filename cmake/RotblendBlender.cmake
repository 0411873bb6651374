# Runs a Blender headless. /usr/bin goes first on PATH: a pyenv python3 ahead of it has been seen to
# hide Debian's numpy from Debian's Blender.
set(ROTBLEND_RUN_BLENDER ${CMAKE_COMMAND} -E env "PATH=/usr/bin:$ENV{PATH}" "${ROTBLEND_BLENDER}"
    -b --factory-startup)

# Asks a Blender for its Python's version, include directory and extension suffix, so that the
# native module can be built for it (official builds bundle their own Python).
function(rotblend_query_blender_python)
  if(NOT ROTBLEND_BLENDER)
    message(STATUS "rotblend: no Blender found (set ROTBLEND_BLENDER); the add-on and its tests are skipped")
    return()
  endif()
  execute_process(
    COMMAND ${ROTBLEND_RUN_BLENDER} --python-expr
      "import sys, sysconfig; print('ROTBLEND_PY|%d.%d|%s|%s|' % (sys.version_info[:2] + (sysconfig.get_paths()['include'], sysconfig.get_config_var('EXT_SUFFIX'))))"
    OUTPUT_VARIABLE out ERROR_VARIABLE err RESULT_VARIABLE rc TIMEOUT 120)
  string(REGEX MATCH "ROTBLEND_PY\\|([^|]*)\\|([^|]*)\\|([^|]*)\\|" found "${out}")
  if(NOT found)
    message(FATAL_ERROR "rotblend: could not ask ${ROTBLEND_BLENDER} for its Python (exit ${rc}):\n${out}\n${err}")
  endif()
  set(BLENDER_PYTHON_VERSION "${CMAKE_MATCH_1}" PARENT_SCOPE)
  set(BLENDER_PYTHON_INCLUDE "${CMAKE_MATCH_2}" CACHE PATH "Python include directory for the Blender module")
  set(BLENDER_PYTHON_EXT_SUFFIX "${CMAKE_MATCH_3}" PARENT_SCOPE)
  message(STATUS "rotblend: ${ROTBLEND_BLENDER} runs Python ${CMAKE_MATCH_1} (suffix ${CMAKE_MATCH_3})")
endfunction()
