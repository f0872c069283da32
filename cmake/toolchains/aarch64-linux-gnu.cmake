# Cross build for 64-bit ARM Linux (Raspberry Pi 4/5, Jetson, most companion computers) with
# Debian's cross compiler (crossbuild-essential-arm64) against an arm64 sysroot of Debian
# packages; scripts/cross-test-arm64.sh makes the sysroot and uses this file.
#
# The sysroot is PINGPOSE_ARM64_SYSROOT (cache variable or environment), by default
# $HOME/.cache/pingpose-arm64-sysroot. It is a separate tree, not the host's multiarch
# dpkg database: Debian 12's libyaml-cpp-dev and libgdal32 (needed by libopencv-imgcodecs406)
# are not Multi-Arch: same, so their arm64 builds cannot be installed beside the amd64 ones.
#
# Tests run under qemu-user: CMAKE_CROSSCOMPILING_EMULATOR is used by ctest and by
# gtest_discover_tests, and by pingpose_runnable() for tests that start the tools.
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)
set(CMAKE_LIBRARY_ARCHITECTURE aarch64-linux-gnu)

set(CMAKE_C_COMPILER aarch64-linux-gnu-gcc)
set(CMAKE_CXX_COMPILER aarch64-linux-gnu-g++)

if(NOT PINGPOSE_ARM64_SYSROOT)
  if(DEFINED ENV{PINGPOSE_ARM64_SYSROOT})
    set(PINGPOSE_ARM64_SYSROOT "$ENV{PINGPOSE_ARM64_SYSROOT}")
  else()
    set(PINGPOSE_ARM64_SYSROOT "$ENV{HOME}/.cache/pingpose-arm64-sysroot")
  endif()
endif()
if(NOT EXISTS "${PINGPOSE_ARM64_SYSROOT}/usr/include/aarch64-linux-gnu")
  message(FATAL_ERROR "no arm64 sysroot at ${PINGPOSE_ARM64_SYSROOT}: "
                      "run scripts/cross-test-arm64.sh, which makes it")
endif()
# try_compile projects read this file again: hand the sysroot on to them.
list(APPEND CMAKE_TRY_COMPILE_PLATFORM_VARIABLES PINGPOSE_ARM64_SYSROOT)

set(CMAKE_SYSROOT "${PINGPOSE_ARM64_SYSROOT}")
set(CMAKE_FIND_ROOT_PATH "${PINGPOSE_ARM64_SYSROOT}")
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)

# pkg-config (libsodium, libzstd) reads the sysroot's .pc files and prefixes their paths.
set(ENV{PKG_CONFIG_SYSROOT_DIR} "${PINGPOSE_ARM64_SYSROOT}")
set(ENV{PKG_CONFIG_LIBDIR}
    "${PINGPOSE_ARM64_SYSROOT}/usr/lib/aarch64-linux-gnu/pkgconfig:${PINGPOSE_ARM64_SYSROOT}/usr/share/pkgconfig")
set(ENV{PKG_CONFIG_PATH} "")

find_program(PINGPOSE_QEMU_AARCH64 qemu-aarch64)
if(PINGPOSE_QEMU_AARCH64)
  set(CMAKE_CROSSCOMPILING_EMULATOR "${PINGPOSE_QEMU_AARCH64};-L;${PINGPOSE_ARM64_SYSROOT}")
endif()
