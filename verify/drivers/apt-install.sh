#!/bin/sh
# apt-install.sh WHO FILE COMPILER COMPILER_PACKAGE PACKAGE...
#
# Debian's PACKAGEs (and COMPILER_PACKAGE where COMPILER is not on the PATH) installed quietly
# as root, or through sudo, for a build that needs FILE: the package lists are updated only if
# the first try fails; apt and dpkg take one lock, so builds that run side by side under
# `make -j` take their turns ($APT_LOCK, default `flock /tmp/lieverify-apt.lock`). Fails,
# naming WHO, where this user cannot install or FILE is still missing afterwards. Used by the
# drivers' Makefiles and the reference kernel's (reference/precise/native/Makefile).
set -u
who=$1 file=$2 compiler=$3 compiler_package=$4
shift 4
pkgs="$*"
command -v "$compiler" >/dev/null 2>&1 || pkgs="$pkgs $compiler_package"
lock=${APT_LOCK:-flock /tmp/lieverify-apt.lock}
apt="DEBIAN_FRONTEND=noninteractive apt-get -qq -y --no-install-recommends"
if [ "$(id -u)" = 0 ]; then sudo=
elif command -v sudo >/dev/null 2>&1; then sudo="sudo -n"
else echo "$who: $file is missing and this user cannot install $pkgs (need root)"; exit 1; fi
echo "$who: installing $pkgs"
# shellcheck disable=SC2086 # the words of $sudo, $lock, $apt and $pkgs are meant to split
$sudo $lock env $apt install $pkgs >/dev/null 2>&1 ||
  { $sudo $lock apt-get -qq update >/dev/null && $sudo $lock env $apt install $pkgs >/dev/null; }
test -f "$file" || { echo "$who: $file still missing after installing $pkgs"; exit 1; }
