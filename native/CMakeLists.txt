find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Python3 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 2.6 CONFIG REQUIRED)

set(ROTBLEND_WARNINGS -Wall -Wextra)

# The rotation math: header-only pieces plus the compiled engine.
add_library(rotblend_core STATIC src/resample.cpp src/playback.cpp src/matrix_functions.cpp src/metrics.cpp)
target_include_directories(rotblend_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(rotblend_core PUBLIC Eigen3::Eigen)
# errno is never read: lets sin and cos of one angle become one sincos call.
target_compile_options(rotblend_core PUBLIC ${ROTBLEND_WARNINGS} -fno-math-errno)
# The AVX2 kernel: its own file and flags, chosen at run time by a processor check.
option(ROTBLEND_AVX2 "Build the AVX2/FMA kernel (x86-64, chosen at run time)" ON)
if(ROTBLEND_AVX2 AND CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64" AND CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  target_sources(rotblend_core PRIVATE src/pyramid_avx2.cpp)
  set_source_files_properties(src/pyramid_avx2.cpp PROPERTIES COMPILE_OPTIONS "-mavx2;-mfma")
  target_compile_definitions(rotblend_core PRIVATE ROTBLEND_AVX2)
endif()
find_package(Threads REQUIRED)
target_link_libraries(rotblend_core PUBLIC Threads::Threads)

# `import rotblend` for the Python that CMake found (scripts, tests, pipelines without Blender).
pybind11_add_module(rotblend_python python/module.cpp)
set_target_properties(rotblend_python PROPERTIES OUTPUT_NAME rotblend
                      LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/python)
target_link_libraries(rotblend_python PRIVATE rotblend_core)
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
    add_library(rotblend_blender MODULE python/module.cpp)
    target_include_directories(rotblend_blender PRIVATE ${BLENDER_PYTHON_INCLUDE})
    target_link_libraries(rotblend_blender PRIVATE rotblend_core pybind11::headers)
    target_compile_definitions(rotblend_blender PRIVATE ROTBLEND_VERSION="${PROJECT_VERSION}")
    set_target_properties(rotblend_blender PROPERTIES OUTPUT_NAME rotblend PREFIX "" SUFFIX "${BLENDER_PYTHON_EXT_SUFFIX}"
                          CXX_VISIBILITY_PRESET hidden LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/blender-python)
    set(ROTBLEND_BLENDER_MODULE rotblend_blender CACHE INTERNAL "")
  endif()
endif()

if(ROTBLEND_TESTS)
  find_package(GTest REQUIRED)
  add_executable(rotblend_tests tests/so3_test.cpp tests/quaternion_test.cpp tests/euler_test.cpp
                 tests/matrix_functions_test.cpp tests/resample_test.cpp tests/intent_test.cpp tests/metrics_test.cpp)
  target_link_libraries(rotblend_tests PRIVATE rotblend_core GTest::gtest_main)
  include(GoogleTest)
  gtest_discover_tests(rotblend_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS native)
endif()

if(ROTBLEND_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_executable(rotblend_bench bench/resample_bench.cpp)
  target_link_libraries(rotblend_bench PRIVATE rotblend_core benchmark::benchmark)
endif()
