# Cross build for the aarch64 mission computer with Debian's g++-aarch64-linux-gnu.
#
# Target: a generic ARMv8-A Linux computer of the Cortex-A53 / Cortex-A72 class
# (for example an i.MX8M, RK3399 or Raspberry Pi 4 class board). The code is
# built for plain armv8-a and tuned for the Cortex-A72, so one binary runs on
# both; nothing needs crypto, SVE or v8.2 extensions.
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)
set(CMAKE_LIBRARY_ARCHITECTURE aarch64-linux-gnu)

set(CMAKE_C_COMPILER aarch64-linux-gnu-gcc)
set(CMAKE_CXX_COMPILER aarch64-linux-gnu-g++)
set(CMAKE_C_FLAGS_INIT "-march=armv8-a -mtune=cortex-a72")
set(CMAKE_CXX_FLAGS_INIT "-march=armv8-a -mtune=cortex-a72")

# The cross sysroot holds libc/libstdc++; Debian's multiarch arm64 -dev
# packages (CppUTest, libyaml) live under /usr/lib/aarch64-linux-gnu.
set(CMAKE_FIND_ROOT_PATH /usr/aarch64-linux-gnu)
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY BOTH)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE BOTH)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE BOTH)
set(ENV{PKG_CONFIG_LIBDIR} /usr/lib/aarch64-linux-gnu/pkgconfig)

# Executables are linked statically: they copy into a bare initramfs as they
# are, and qemu-aarch64 7.2 hangs in pthread_create for dynamically linked
# arm64 programs (a static one runs). The libcamera backend, which needs the
# shared libcamera, is the exception (see hal/linux).
set(CMAKE_EXE_LINKER_FLAGS_INIT "-static")
set(AARVIS_STATIC_EXECUTABLES ON CACHE BOOL "executables are linked statically")

# ctest runs the cross-built tests under user-mode emulation (no binfmt_misc
# on the build machines). Floating-point code is ~50x slower there.
set(CMAKE_CROSSCOMPILING_EMULATOR qemu-aarch64;-L;/usr/aarch64-linux-gnu)
