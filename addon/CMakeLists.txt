# The add-on as a user installs it: build/addon/rotblend_addon (used by scripts/rotblend and the
# tests) and the two zips beside it, with the native module built for ROTBLEND_BLENDER's Python.
if(NOT ROTBLEND_BLENDER_MODULE)
  return()
endif()
file(GLOB_RECURSE ROTBLEND_ADDON_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.py)
set(ROTBLEND_ADDON_DIR ${PROJECT_BINARY_DIR}/addon CACHE INTERNAL "")
# the native module for the Blender's Python, and those for ROTBLEND_EXTRA_PYTHONS ("|"-separated),
# with the package rotblend that gives their names
set(modules "$<TARGET_FILE:${ROTBLEND_BLENDER_MODULE}>")
foreach(m ${ROTBLEND_EXTRA_MODULES})
  string(APPEND modules "|$<TARGET_FILE:${m}>")
endforeach()
string(REPLACE ";" "|" package "${ROTBLEND_PACKAGE_FILES}")
add_custom_command(
  OUTPUT ${ROTBLEND_ADDON_DIR}/rotblend-${PROJECT_VERSION}-legacy.zip
         ${ROTBLEND_ADDON_DIR}/rotblend-${PROJECT_VERSION}-extension.zip
  COMMAND ${CMAKE_COMMAND} -DSRC=${CMAKE_CURRENT_SOURCE_DIR} "-DMODULES=${modules}"
          "-DPACKAGE=${package}" -DPYTHON=${Python3_EXECUTABLE} -DWHEEL=${PROJECT_SOURCE_DIR}/scripts/wheel.py
          -DMANIFEST=${PROJECT_SOURCE_DIR}/blender_manifest.toml -DOUT=${ROTBLEND_ADDON_DIR}
          -DVERSION=${PROJECT_VERSION} -P ${PROJECT_SOURCE_DIR}/cmake/StageAddon.cmake
  DEPENDS ${ROTBLEND_ADDON_SOURCES} ${ROTBLEND_PACKAGE_FILES} ${ROTBLEND_BLENDER_MODULE} ${ROTBLEND_EXTRA_MODULES} ${PROJECT_SOURCE_DIR}/blender_manifest.toml
          ${PROJECT_SOURCE_DIR}/cmake/StageAddon.cmake ${PROJECT_SOURCE_DIR}/scripts/wheel.py ${PROJECT_SOURCE_DIR}/pyproject.toml
  COMMENT "Assembling the rotblend add-on and its zips" VERBATIM)
add_custom_target(addon ALL DEPENDS ${ROTBLEND_ADDON_DIR}/rotblend-${PROJECT_VERSION}-legacy.zip)
