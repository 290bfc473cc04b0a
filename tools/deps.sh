#!/bin/sh
# Installs the Debian packages skein needs, only those missing. Used by make test/demo/bench
# and .ci/run. As root it runs apt-get directly; otherwise through sudo if available.
need="gcc make pkg-config binutils clang libclang-rt-14-dev libcmocka-dev libopenblas-dev libtiff-dev libexpat1-dev python3 python3-vtk9"
missing=""
for p in $need; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing="$missing $p"
done
[ -z "$missing" ] && exit 0
echo "deps: installing missing Debian packages:$missing"
if [ "$(id -u)" -eq 0 ]; then SUDO=""; elif command -v sudo >/dev/null; then SUDO="sudo"; else
    echo "deps: not root and no sudo; please install:$missing" >&2; exit 1; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq || exit 1
$SUDO apt-get install -y -qq --no-install-recommends $missing >/dev/null || exit 1
