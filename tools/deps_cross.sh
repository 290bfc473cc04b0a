#!/bin/sh
# Installs what the cross builds need, only the packages that are missing (never removes
# one): the Cortex-M toolchain (gcc-arm-none-eabi + newlib), the aarch64 cross compiler,
# qemu-user to run its tests, and the arm64 (multi-arch) libraries the unit tests link
# (cmocka, libtiff, expat). Used by .ci/run; as root it runs apt-get directly, else sudo.
need="gcc-arm-none-eabi libnewlib-arm-none-eabi gcc-aarch64-linux-gnu qemu-user"
need_arm64="libcmocka-dev:arm64 libtiff-dev:arm64 libexpat1-dev:arm64"
missing=""
for p in $need $need_arm64; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing="$missing $p"
done
[ -z "$missing" ] && exit 0
echo "deps_cross: installing missing Debian packages:$missing"
if [ "$(id -u)" -eq 0 ]; then SUDO=""; elif command -v sudo >/dev/null; then SUDO="sudo"; else
    echo "deps_cross: not root and no sudo; please install:$missing" >&2; exit 1; fi
export DEBIAN_FRONTEND=noninteractive
# arm64 packages need the foreign architecture (adding it again is harmless)
dpkg --print-foreign-architectures | grep -qx arm64 || $SUDO dpkg --add-architecture arm64 || exit 1
$SUDO apt-get update -qq || exit 1
$SUDO apt-get install -y -qq --no-install-recommends $missing >/dev/null || exit 1
