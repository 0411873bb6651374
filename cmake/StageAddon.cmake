# cmake -DSRC=<addon dir> -DMODULES=<native module files, |-separated> -DPACKAGE=<the package rotblend's
#       files, |-separated> -DMANIFEST=<blender_manifest.toml> -DOUT=<dir> -DVERSION=<x.y.z>
#       -DPYTHON=<python3> -DWHEEL=<scripts/wheel.py> -P StageAddon.cmake
# Lays out OUT/rotblend_addon (the add-on, with the package rotblend inside, holding the compiled
# modules rotblend._core: one per Python, each named by its EXT_SUFFIX, so that Python imports the one
# it can load) and makes OUT/rotblend-<version>-legacy.zip of it (Blender 3.x: Preferences > Add-ons >
# Install), and OUT/rotblend-<version>-extension.zip (Blender 4.2+: the manifest at the root, the
# package as one wheel per Python in wheels/, which the manifest lists).
set(pkg ${OUT}/rotblend_addon)
file(REMOVE_RECURSE ${pkg} ${OUT}/extension)
file(GLOB_RECURSE sources RELATIVE ${SRC} ${SRC}/*.py)
foreach(f ${sources})
  if(NOT f MATCHES "__pycache__")
    get_filename_component(dir ${f} DIRECTORY)
    file(COPY ${SRC}/${f} DESTINATION ${pkg}/${dir})
  endif()
endforeach()
# one version, the project's (CMakeLists.txt): written into bl_info here and into the manifest below
string(REPLACE "." ", " version_tuple "${VERSION}")
file(READ ${pkg}/__init__.py init)
string(REGEX REPLACE "\"version\": \\([0-9, ]+\\),[^\n]*" "\"version\": (${version_tuple})," staged "${init}")
if(staged STREQUAL init)
  message(FATAL_ERROR "no \"version\": (x, y, z) in bl_info of ${SRC}/__init__.py to write ${VERSION} into")
endif()
file(WRITE ${pkg}/__init__.py "${staged}")
file(COPY ${pkg}/ DESTINATION ${OUT}/extension)  # the extension, before the package goes in
string(REPLACE "|" ";" modules "${MODULES}")
string(REPLACE "|" ";" package "${PACKAGE}")
foreach(m ${modules} ${package})
  file(COPY ${m} DESTINATION ${pkg}/rotblend)
endforeach()
# Blender 4.2+ takes native code as wheels the manifest lists, and installs the one for its Python
set(wheel_list)
foreach(m ${modules})
  execute_process(COMMAND ${PYTHON} ${WHEEL} ${OUT}/extension/wheels ${VERSION} ${m} ${package}
                  OUTPUT_VARIABLE wheel OUTPUT_STRIP_TRAILING_WHITESPACE RESULT_VARIABLE rc)
  if(rc)
    message(FATAL_ERROR "could not pack the wheel of ${m}")
  endif()
  get_filename_component(wheel ${wheel} NAME)
  list(APPEND wheel_list "\"./wheels/${wheel}\"")
endforeach()
list(JOIN wheel_list ", " wheel_list)
file(READ ${MANIFEST} manifest)
string(REGEX REPLACE "\nversion = \"[^\"]*\"[^\n]*" "\nversion = \"${VERSION}\"\nwheels = [${wheel_list}]" staged
       "${manifest}")
if(staged STREQUAL manifest)
  message(FATAL_ERROR "no version = \"x.y.z\" line in ${MANIFEST} to write ${VERSION} into")
endif()
file(WRITE ${OUT}/extension/blender_manifest.toml "${staged}")
execute_process(COMMAND ${CMAKE_COMMAND} -E tar cf ${OUT}/rotblend-${VERSION}-legacy.zip --format=zip rotblend_addon
                WORKING_DIRECTORY ${OUT} RESULT_VARIABLE rc)
if(rc)
  message(FATAL_ERROR "could not make the legacy zip")
endif()
file(GLOB ext_files RELATIVE ${OUT}/extension ${OUT}/extension/*)
execute_process(COMMAND ${CMAKE_COMMAND} -E tar cf ${OUT}/rotblend-${VERSION}-extension.zip --format=zip ${ext_files}
                WORKING_DIRECTORY ${OUT}/extension RESULT_VARIABLE rc)
if(rc)
  message(FATAL_ERROR "could not make the extension zip")
endif()
