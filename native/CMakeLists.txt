# No version in find_package: Eigen's config accepts only its own major version (5.x would refuse
# "3.4"), and pybind11's likewise; the lowest each needs is checked instead.
find_package(Eigen3 REQUIRED NO_MODULE)
# The sanitizer preset (CMakePresets.json "sanitize"): the core and its tests under AddressSanitizer
# and UndefinedBehaviorSanitizer, and the libFuzzer harnesses (clang).
if(ROTBLEND_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()
if(ROTBLEND_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()
if(Eigen3_VERSION VERSION_LESS 3.4)
  message(FATAL_ERROR "rotblend: Eigen ${Eigen3_VERSION} found; it needs Eigen 3.4 or later (libeigen3-dev)")
endif()
if(ROTBLEND_PYTHON)
  find_package(pybind11 CONFIG REQUIRED)
  if(pybind11_VERSION VERSION_LESS 2.10)
    message(FATAL_ERROR "rotblend: pybind11 ${pybind11_VERSION} found; it needs 2.10 or later (pybind11-dev)")
  endif()
endif()

set(ROTBLEND_WARNINGS -Wall -Wextra)

# The rotation math: header-only pieces plus the compiled engine.
add_library(rotblend_core STATIC src/resample.cpp src/validate.cpp src/playback.cpp src/matrix_functions.cpp
            src/metrics.cpp src/fcurve.cpp src/fit.cpp src/hermite.cpp src/c2_spline.cpp src/tracks.cpp
            src/background_loop.cpp src/smooth.cpp)
target_include_directories(rotblend_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(rotblend_core PUBLIC Eigen3::Eigen)
# errno is never read: lets sin and cos of one angle become one sincos call.
target_compile_options(rotblend_core PUBLIC ${ROTBLEND_WARNINGS} -fno-math-errno)
# The AVX2 kernel: its own file and flags, chosen at run time by a processor check.
option(ROTBLEND_AVX2 "Build the AVX2/FMA kernel (x86-64, chosen at run time)" ON)
if(ROTBLEND_AVX2 AND CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64" AND CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  target_sources(rotblend_core PRIVATE src/kernels_avx2.cpp)
  set_source_files_properties(src/kernels_avx2.cpp PROPERTIES COMPILE_OPTIONS "-mavx2;-mfma")
  target_compile_definitions(rotblend_core PUBLIC ROTBLEND_AVX2)  # public: the tests reach the kernels too
endif()
find_package(Threads REQUIRED)
target_link_libraries(rotblend_core PUBLIC Threads::Threads)

if(ROTBLEND_PYTHON)
# The binding: module.cpp and one file per area (python/bind_*.cpp), sharing python/arrays.hpp.
set(ROTBLEND_BINDING_SOURCES python/module.cpp python/bind_math.cpp python/bind_tracks.cpp python/bind_compare.cpp
    python/bind_resample.cpp python/bind_playback.cpp python/bind_keys.cpp
    python/bind_smooth.cpp)
# `import rotblend` for the Python that CMake found (scripts, tests, pipelines without Blender): the
# package python/rotblend, staged with its compiled module _core in build/python/rotblend, and what
# `pip install .` (pyproject.toml, scikit-build-core) installs.
file(GLOB ROTBLEND_PACKAGE_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/python/rotblend/*)
set(ROTBLEND_PACKAGE_FILES "${ROTBLEND_PACKAGE_FILES}" CACHE INTERNAL "")
pybind11_add_module(rotblend_python ${ROTBLEND_BINDING_SOURCES})
set_target_properties(rotblend_python PROPERTIES OUTPUT_NAME _core
                      LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/python/rotblend)
set(staged_package)
foreach(f ${ROTBLEND_PACKAGE_FILES})
  get_filename_component(name ${f} NAME)
  add_custom_command(OUTPUT ${PROJECT_BINARY_DIR}/python/rotblend/${name} DEPENDS ${f}
                     COMMAND ${CMAKE_COMMAND} -E copy ${f} ${PROJECT_BINARY_DIR}/python/rotblend/${name})
  list(APPEND staged_package ${PROJECT_BINARY_DIR}/python/rotblend/${name})
endforeach()
add_custom_target(rotblend_package ALL DEPENDS ${staged_package})
install(TARGETS rotblend_python LIBRARY DESTINATION rotblend COMPONENT python)
install(FILES ${ROTBLEND_PACKAGE_FILES} DESTINATION rotblend COMPONENT python)
target_link_libraries(rotblend_python PRIVATE rotblend_core)
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")  # pybind11's -flto links serially, with a warning saying so
  target_link_options(rotblend_python PRIVATE -flto=auto)
endif()
target_compile_definitions(rotblend_python PRIVATE ROTBLEND_VERSION="${PROJECT_VERSION}")

# The same module for the Python of ROTBLEND_BLENDER, bundled into the add-on. Where that Python is
# the one above (Debian's Blender), the module above serves.
rotblend_query_blender_python()
if(BLENDER_PYTHON_VERSION)
  if(BLENDER_PYTHON_INCLUDE STREQUAL Python3_INCLUDE_DIRS AND
     BLENDER_PYTHON_EXT_SUFFIX STREQUAL "${PYTHON_MODULE_EXTENSION}")
    set(ROTBLEND_BLENDER_MODULE rotblend_python CACHE INTERNAL "")
  else()
    if(NOT EXISTS "${BLENDER_PYTHON_INCLUDE}/Python.h")
      message(FATAL_ERROR "rotblend: ${BLENDER_PYTHON_INCLUDE} has no Python.h. Install the headers of Python "
        "${BLENDER_PYTHON_VERSION} (e.g. python${BLENDER_PYTHON_VERSION}-dev) and pass -DBLENDER_PYTHON_INCLUDE=<dir>")
    endif()
    add_library(rotblend_blender MODULE ${ROTBLEND_BINDING_SOURCES})
    target_include_directories(rotblend_blender PRIVATE ${BLENDER_PYTHON_INCLUDE})
    target_link_libraries(rotblend_blender PRIVATE rotblend_core pybind11::headers)
    target_compile_definitions(rotblend_blender PRIVATE ROTBLEND_VERSION="${PROJECT_VERSION}")
    set_target_properties(rotblend_blender PROPERTIES OUTPUT_NAME _core PREFIX "" SUFFIX "${BLENDER_PYTHON_EXT_SUFFIX}"
                          CXX_VISIBILITY_PRESET hidden LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/blender-python)
    set(ROTBLEND_BLENDER_MODULE rotblend_blender CACHE INTERNAL "")
  endif()
endif()

# The same module for more Pythons, bundled beside it, so that one zip serves official Blender 4.2 to
# 5.0 (CPython 3.11) and 5.1+ (3.13); Python picks the file of its own EXT_SUFFIX. Each entry is the
# include directory of a Python in another Debian root (ROOT/usr/include/python3.N, as scripts/matrix.sh
# makes them): its multiarch pyconfig.h and, where the root has one, its pybind11 (one that knows
# that Python) come from the same root; the compiler and the C library headers are this system's.
set(ROTBLEND_EXTRA_PYTHONS "" CACHE STRING "More Python include directories (ROOT/usr/include/python3.N) to bundle the module for")
set(ROTBLEND_EXTRA_MODULES "" CACHE INTERNAL "")
set(extra_modules)
foreach(inc ${ROTBLEND_EXTRA_PYTHONS})
  if(NOT inc MATCHES "^(.*)/usr/include/python3\\.([0-9]+)/?$" OR NOT EXISTS "${inc}/Python.h")
    message(FATAL_ERROR "rotblend: ROTBLEND_EXTRA_PYTHONS entry ${inc} is no ROOT/usr/include/python3.N with a Python.h")
  endif()
  set(root "${CMAKE_MATCH_1}")
  set(minor "${CMAKE_MATCH_2}")
  set(suffix ".cpython-3${minor}-x86_64-linux-gnu.so")
  if(suffix STREQUAL BLENDER_PYTHON_EXT_SUFFIX)
    continue()  # the Blender's own Python: that module is there already
  endif()
  set(shim ${PROJECT_BINARY_DIR}/pythons/3.${minor})  # only that root's Python and pybind11 headers
  file(MAKE_DIRECTORY ${shim}/x86_64-linux-gnu)
  file(CREATE_LINK ${root}/usr/include/x86_64-linux-gnu/python3.${minor} ${shim}/x86_64-linux-gnu/python3.${minor} SYMBOLIC)
  set(pybind11_include ${pybind11_INCLUDE_DIRS})
  if(EXISTS ${root}/usr/include/pybind11/pybind11.h)
    file(CREATE_LINK ${root}/usr/include/pybind11 ${shim}/pybind11 SYMBOLIC)
    set(pybind11_include ${shim})
  endif()
  add_library(rotblend_py3${minor} MODULE ${ROTBLEND_BINDING_SOURCES})
  target_include_directories(rotblend_py3${minor} PRIVATE ${pybind11_include} ${inc} ${shim})
  target_link_libraries(rotblend_py3${minor} PRIVATE rotblend_core)
  target_compile_definitions(rotblend_py3${minor} PRIVATE ROTBLEND_VERSION="${PROJECT_VERSION}")
  set_target_properties(rotblend_py3${minor} PROPERTIES OUTPUT_NAME _core PREFIX "" SUFFIX "${suffix}"
                        CXX_VISIBILITY_PRESET hidden
                        LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/extra-python/3.${minor})
  list(APPEND extra_modules rotblend_py3${minor})
  message(STATUS "rotblend: also bundling the module for Python 3.${minor} (${inc})")
endforeach()
set(ROTBLEND_EXTRA_MODULES "${extra_modules}" CACHE INTERNAL "")
endif()  # ROTBLEND_PYTHON

if(ROTBLEND_TESTS)
  find_package(GTest REQUIRED)
  add_executable(rotblend_tests tests/so3_test.cpp tests/quaternion_test.cpp tests/euler_test.cpp
                 tests/matrix_functions_test.cpp tests/resample_test.cpp tests/intent_test.cpp tests/playback_test.cpp
                 tests/metrics_test.cpp tests/fit_test.cpp tests/c2_test.cpp
                 tests/in_chunks_test.cpp tests/hermite_test.cpp tests/clamped_tangent_test.cpp
                 tests/arc_length_test.cpp tests/smooth_test.cpp)
  target_link_libraries(rotblend_tests PRIVATE rotblend_core GTest::gtest_main)
  target_include_directories(rotblend_tests PRIVATE src)  # the AVX2 kernels' and in_chunks' own headers
  include(GoogleTest)
  gtest_discover_tests(rotblend_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS native)
endif()

if(ROTBLEND_FUZZ)
  add_subdirectory(fuzz)
endif()

if(ROTBLEND_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_executable(rotblend_bench bench/resample_bench.cpp)
  target_link_libraries(rotblend_bench PRIVATE rotblend_core benchmark::benchmark)
endif()
