cmake_minimum_required(VERSION 3.18)
project(rotblend VERSION 0.1.0 DESCRIPTION "Smooth rotation baking for Blender" LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(ROTBLEND_TESTS "Build and register the tests" ON)
option(ROTBLEND_BENCHMARKS "Build the C++ benchmarks (Google Benchmark)" ON)
option(ROTBLEND_PYTHON "Build the Python modules, the add-on and their tests (off: the C++ core and its tests)" ON)
option(ROTBLEND_SANITIZE "Build the C++ core and tests with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(ROTBLEND_FUZZ "Build the libFuzzer harnesses (clang) and register their short runs as tests" OFF)
find_program(ROTBLEND_BLENDER_DEFAULT blender)
set(ROTBLEND_BLENDER "${ROTBLEND_BLENDER_DEFAULT}" CACHE FILEPATH
    "The Blender the add-on is built for: its Python decides the native module's ABI")

# At the top: tests/ runs the Python tests with the interpreter found here (newer CMake keeps
# Python3_EXECUTABLE in the directory that found it, not in the cache).
if(ROTBLEND_PYTHON)
  find_package(Python3 REQUIRED COMPONENTS Interpreter Development.Module)
  list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
  include(RotblendBlender)
endif()

if(ROTBLEND_TESTS)
  enable_testing()
endif()
add_subdirectory(native)
if(ROTBLEND_PYTHON)
  add_subdirectory(addon)
  if(ROTBLEND_TESTS)
    add_subdirectory(tests)
  endif()
endif()
