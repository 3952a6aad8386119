cmake_minimum_required(VERSION 3.25)
project(famc VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(FAMC_WERROR "Treat compiler warnings as errors" OFF)
option(FAMC_BUILD_TESTS "Build the GoogleTest suite" ON)
option(FAMC_BUILD_FUZZERS "Build the libFuzzer targets of tests/fuzz (clang only)" OFF)

find_package(Eigen3 REQUIRED NO_MODULE)
find_package(pugixml REQUIRED)
find_package(fmt REQUIRED)
find_package(draco REQUIRED)
find_package(meshoptimizer REQUIRED)

add_compile_options(-Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion)
if(FAMC_WERROR)
  add_compile_options(-Werror)
endif()

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(FamcSyntax)

# Where the shared reference material (conformance streams, bench, data) lives.
set(FAMC_SHARED_DIR "${CMAKE_CURRENT_SOURCE_DIR}/../shared" CACHE PATH "Reference material")

add_subdirectory(tools/famc-gen)
add_subdirectory(codec)
add_subdirectory(conformance)
add_subdirectory(tools)
include(FamcInstall)

if(FAMC_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(FAMC_BUILD_FUZZERS)
  add_subdirectory(tests/fuzz)
endif()
