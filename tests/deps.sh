#!/bin/sh
# SPDX-License-Identifier: Apache-2.0
# Install what the build and tests need on a Debian machine, if missing.
need=""
command -v cc >/dev/null 2>&1 || need="$need build-essential"
command -v c++ >/dev/null 2>&1 || need="$need g++"
command -v make >/dev/null 2>&1 || need="$need make"
command -v pkg-config >/dev/null 2>&1 || need="$need pkg-config"
[ -f /usr/include/eigen3/Eigen/Dense ] || need="$need libeigen3-dev"
command -v clang >/dev/null 2>&1 || need="$need clang"
ls /usr/lib/llvm-14/lib/clang/*/lib/linux/libclang_rt.fuzzer-x86_64.a >/dev/null 2>&1 || need="$need libclang-rt-14-dev"
command -v cppcheck >/dev/null 2>&1 || need="$need cppcheck"
command -v clang-tidy >/dev/null 2>&1 || need="$need clang-tidy"
command -v valgrind >/dev/null 2>&1 || need="$need valgrind"
command -v arm-none-eabi-gcc >/dev/null 2>&1 || need="$need gcc-arm-none-eabi"
[ -d /usr/lib/arm-none-eabi/newlib ] || [ -f /usr/lib/arm-none-eabi/lib/libc.a ] || need="$need libnewlib-arm-none-eabi"
command -v qemu-system-arm >/dev/null 2>&1 || need="$need qemu-system-arm"
[ -f /usr/include/ceres/ceres.h ] || need="$need libceres-dev"
/usr/bin/python3 -c 'import scipy.stats' 2>/dev/null || need="$need python3-scipy"
/usr/bin/python3 -c 'import matplotlib' 2>/dev/null || need="$need python3-matplotlib"
/usr/bin/python3 -c 'import cv2' 2>/dev/null || need="$need python3-opencv"
/usr/bin/python3 -c 'import yaml' 2>/dev/null || need="$need python3-yaml"
command -v qemu-system-x86_64 >/dev/null 2>&1 || need="$need qemu-system-x86"
[ -f /usr/include/gpiod.h ] || need="$need libgpiod-dev"
pkg-config --exists aravis-0.8 2>/dev/null || need="$need libaravis-dev libusb-1.0-0-dev" # libaravis-dev leaves out the libusb headers its .pc requires
command -v arv-fake-gv-camera-0.8 >/dev/null 2>&1 || need="$need aravis-tools"
[ -f /usr/include/opencv4/opencv2/imgcodecs.hpp ] || need="$need libopencv-dev"
[ -f /usr/include/opencv4/opencv2/aruco.hpp ] || need="$need libopencv-contrib-dev"
[ -f /usr/include/apriltag/apriltag.h ] || need="$need libapriltag-dev"
command -v cansend >/dev/null 2>&1 || need="$need can-utils"
command -v cpio >/dev/null 2>&1 || need="$need cpio"
/usr/bin/python3 -c 'import ensurepip' 2>/dev/null || need="$need python3-venv"
[ -z "$need" ] && exit 0
if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1; then
  echo "deps: installing$need"
  apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq $need >/dev/null || {
    echo "deps: apt-get install$need failed" >&2; exit 1; }
else
  echo "deps: missing$need; install them (Debian: apt-get install$need)" >&2
  exit 1
fi
