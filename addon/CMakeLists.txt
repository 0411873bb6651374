# The add-on as a user installs it: build/addon/rotblend_addon (used by scripts/rotblend and the
# tests) and the two zips beside it, with the native module built for ROTBLEND_BLENDER's Python.
if(NOT ROTBLEND_BLENDER_MODULE)
  return()
endif()
file(GLOB_RECURSE ROTBLEND_ADDON_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.py)
set(ROTBLEND_ADDON_DIR ${PROJECT_BINARY_DIR}/addon CACHE INTERNAL "")
add_custom_command(
  OUTPUT ${ROTBLEND_ADDON_DIR}/rotblend-${PROJECT_VERSION}-legacy.zip
         ${ROTBLEND_ADDON_DIR}/rotblend-${PROJECT_VERSION}-extension.zip
  COMMAND ${CMAKE_COMMAND} -DSRC=${CMAKE_CURRENT_SOURCE_DIR} -DMODULE=$<TARGET_FILE:${ROTBLEND_BLENDER_MODULE}>
          -DMANIFEST=${PROJECT_SOURCE_DIR}/blender_manifest.toml -DOUT=${ROTBLEND_ADDON_DIR}
          -DVERSION=${PROJECT_VERSION} -P ${PROJECT_SOURCE_DIR}/cmake/StageAddon.cmake
  DEPENDS ${ROTBLEND_ADDON_SOURCES} ${ROTBLEND_BLENDER_MODULE} ${PROJECT_SOURCE_DIR}/blender_manifest.toml
          ${PROJECT_SOURCE_DIR}/cmake/StageAddon.cmake
  COMMENT "Assembling the rotblend add-on and its zips")
add_custom_target(addon ALL DEPENDS ${ROTBLEND_ADDON_DIR}/rotblend-${PROJECT_VERSION}-legacy.zip)
