cmake_minimum_required(VERSION 3.25)
project(pingpose VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(PINGPOSE_WERROR "Treat warnings as errors" OFF)
option(PINGPOSE_BUILD_TESTS "Build the tests" ON)
option(PINGPOSE_BUILD_BENCHMARKS "Build the benchmarks" ON)
option(PINGPOSE_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
# Modules to leave out of this build tree. Only "groundstation" can be left out, and only its
# Qt GUI is (a machine without Qt, the sanitizer tree): its Qt-free core and pingpose-ctl
# build everywhere; every other module is a dependency of the agent.
set(PINGPOSE_SKIP_MODULES "" CACHE STRING "Modules not to build (only: groundstation)")
foreach(module IN LISTS PINGPOSE_SKIP_MODULES)
  if(NOT module STREQUAL "groundstation")
    message(FATAL_ERROR "PINGPOSE_SKIP_MODULES: '${module}' cannot be left out (only groundstation can)")
  endif()
endforeach()

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER "${CCACHE_PROGRAM}")
endif()

add_compile_options(-Wall -Wextra)
if(PINGPOSE_WERROR)
  add_compile_options(-Werror)
endif()
if(PINGPOSE_SANITIZE)
  # Undefined behaviour aborts (no recovery) so that a test with UB fails.
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs calib3d)
find_package(yaml-cpp REQUIRED)
find_package(Threads REQUIRED)

# Where the default resources live, so tools find them from a build tree.
set(PINGPOSE_RESOURCE_DIR "${CMAKE_CURRENT_SOURCE_DIR}/resources")

if(PINGPOSE_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
endif()

# pingpose_add_test(NAME SOURCES a.cpp b.cpp LIBS lib1 lib2): one GoogleTest binary in ctest.
function(pingpose_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS;PROPERTIES" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    PINGPOSE_RESOURCE_DIR="${PINGPOSE_RESOURCE_DIR}"
    PINGPOSE_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/data")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600 ${ARG_PROPERTIES})
endfunction()

# pingpose_runnable(VAR target): in VAR, a path a test can exec to run the target: its binary,
# or when cross-compiling with an emulator a script that execs it under the emulator (a test
# running in qemu-user cannot exec a foreign binary without binfmt_misc). The script execs, so
# signals sent to the child reach the emulated program.
function(pingpose_runnable var target)
  if(CMAKE_CROSSCOMPILING AND CMAKE_CROSSCOMPILING_EMULATOR)
    set(script "${CMAKE_BINARY_DIR}/emulated/${target}")
    get_property(done GLOBAL PROPERTY PINGPOSE_RUNNABLE_${target})
    if(NOT done)
      set_property(GLOBAL PROPERTY PINGPOSE_RUNNABLE_${target} TRUE)
      list(JOIN CMAKE_CROSSCOMPILING_EMULATOR "' '" emulator)
      file(GENERATE OUTPUT "${script}"
        CONTENT "#!/bin/sh\nexec '${emulator}' '$<TARGET_FILE:${target}>' \"$@\"\n"
        FILE_PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE
                         WORLD_READ WORLD_EXECUTE)
    endif()
    set(${var} "${script}" PARENT_SCOPE)
  else()
    set(${var} "$<TARGET_FILE:${target}>" PARENT_SCOPE)
  endif()
endfunction()

add_subdirectory(common)
add_subdirectory(protocol)
add_subdirectory(protocol/session)
add_subdirectory(onboard)
add_subdirectory(groundstation)

if(PINGPOSE_BUILD_TESTS)
  add_subdirectory(tests)
endif()
if(PINGPOSE_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
