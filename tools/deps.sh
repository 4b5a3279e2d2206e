#!/bin/sh
# Installs the Debian 12 packages the project needs, only those missing
# (idempotent: nothing is downloaded when everything is there).
set -eu

# cmake: meson finds GDCM (libgdcm-dev, DICOM) through its CMake package.
packages="meson ninja-build pkg-config g++ python3 python3-matplotlib
  libgstreamer1.0-dev libgstreamer-plugins-base1.0-dev libgstrtspserver-1.0-dev gstreamer1.0-tools
  gstreamer1.0-plugins-base gstreamer1.0-plugins-good gstreamer1.0-plugins-bad
  gstreamer1.0-plugins-ugly gstreamer1.0-libav
  libegl-dev libgl-dev libegl-mesa0 libgl1-mesa-dri
  libeigen3-dev liblz4-dev libglm-dev libnifti2-dev libniftiio-dev zlib1g-dev libpng-dev
  libgtest-dev libjpeg-dev ffmpeg clang clang-format libclang-rt-14-dev
  libgdcm-dev cmake"

missing=""
for p in $packages; do
  status=$(dpkg-query -W -f='${Status}' "$p" 2>/dev/null || true)
  case "$status" in
    *"install ok installed"*) ;;
    *) missing="$missing $p" ;;
  esac
done

if [ -z "$missing" ]; then
  echo "deps.sh: all packages present"
  exit 0
fi
echo "deps.sh: installing:$missing"
SUDO=""
[ "$(id -u)" = 0 ] || SUDO=sudo
$SUDO apt-get update
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y --no-install-recommends $missing
