#!/usr/bin/env bash
# Builds lammps/build/lmp_sinterdem: Debian's LAMMPS (liblammps) with the pair style `sinterdem`
# registered in its style table, backed by the C ABI of this crate (capi/, static library).
#
# On a fresh Debian 12 machine (as root, or with sudo) it installs the packages, adds a deb-src
# entry and fetches the headers of the matching Debian source package (`apt-get source lammps`;
# Debian's liblammps-dev lacks most of them), builds the C ABI with cargo and compiles and links
# the driver. Run again, it only redoes what is out of date.
#
# usage: bash lammps/build.sh        (environment: CXX=mpicxx, CXXFLAGS=-O3)
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(dirname "$here")
build=$here/build
mkdir -p "$build"

sudo=""
[ "$(id -u)" -ne 0 ] && sudo="sudo"
apt_install() {
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq "$@" >"$build/apt.log" 2>&1 ||
    { cat "$build/apt.log" >&2; echo "build.sh: apt-get install $* failed" >&2; exit 2; }
}

# 1. Packages: LAMMPS itself (lmp, liblammps), MPI for the compiler wrapper, xz for the sources.
missing=()
command -v lmp >/dev/null || missing+=(lammps)
[ -e /usr/include/lammps/lammps.h ] || missing+=(liblammps-dev)
command -v mpicxx >/dev/null || missing+=(libopenmpi-dev)
command -v mpirun >/dev/null || missing+=(openmpi-bin)
command -v xz >/dev/null || missing+=(xz-utils)
if [ ${#missing[@]} -gt 0 ]; then
  echo "build.sh: installing ${missing[*]}"
  $sudo apt-get update -qq
  apt_install "${missing[@]}"
fi

# 2. The headers of the very version Debian built liblammps from: the class layouts (Pair, Force,
# FixNeighHistory) must match the library byte for byte.
# The source version (a binary rebuild such as +b2 has the same sources).
version=$(dpkg-query -W -f='${source:Version}' liblammps0)
src=$build/lammps-src
stamp=$src/.version
if [ ! -f "$stamp" ] || [ "$(cat "$stamp")" != "$version" ]; then
  if ! apt-get source --print-uris lammps >/dev/null 2>&1; then
    codename=$(. /etc/os-release && echo "$VERSION_CODENAME")
    echo "build.sh: adding a deb-src entry for $codename"
    $sudo tee /etc/apt/sources.list.d/sinterdem-deb-src.sources >/dev/null <<EOF
Types: deb-src
URIs: http://deb.debian.org/debian
Suites: $codename $codename-updates
Components: main
Signed-By: /usr/share/keyrings/debian-archive-keyring.gpg
EOF
    $sudo apt-get update -qq
  fi
  dl=$build/debian-src
  rm -rf "$dl" "$src"
  mkdir -p "$dl" "$src"
  echo "build.sh: apt-get source lammps=$version (headers only are unpacked)"
  # --download-only: the source tree is 80 MB of xz; only src/*.h is needed, so it is not
  # unpacked as a whole (dpkg-source would also apply the packaging patches, which touch only
  # the build system and documentation).
  (cd "$dl" && apt-get source --download-only -qq "lammps=$version" >/dev/null 2>&1) ||
    { echo "build.sh: apt-get source lammps=$version failed" >&2; exit 2; }
  orig=$(ls "$dl"/lammps_*.orig.tar.* | head -n1)
  tar -xf "$orig" -C "$src" --strip-components=1 --wildcards '*/src/*.h'
  rm -rf "$dl"
  echo "$version" >"$stamp"
fi

# 3. The C ABI, a static library (no run-time path to set, one file to copy to a cluster).
command -v cargo >/dev/null || { echo "build.sh: cargo not found (https://rustup.rs)" >&2; exit 2; }
(cd "$root" && cargo build --release -q -p sinterdem-capi)
target=${CARGO_TARGET_DIR:-$root/target}
capi_lib=$target/release/libsinterdem_capi.a
capi_inc=$root/capi/include

# 4. Compile and link, only what is older than its inputs.
CXX=${CXX:-mpicxx}
CXXFLAGS=${CXXFLAGS:--O3}
flags=(-std=c++17 -DLAMMPS_SMALLBIG -I"$here/src" -I"$capi_inc" -I"$src/src")
newer() { # newer OUT IN...: true if OUT is missing or older than an IN
  local out=$1; shift
  [ -e "$out" ] || return 0
  for f in "$@"; do [ "$f" -nt "$out" ] && return 0; done
  return 1
}
for unit in pair_sinterdem main; do
  obj=$build/$unit.o
  if newer "$obj" "$here/src/$unit.cpp" "$here/src/pair_sinterdem.h" "$capi_inc/sinterdem.h" "$stamp"; then
    echo "build.sh: compiling $unit.cpp"
    $CXX $CXXFLAGS "${flags[@]}" -c "$here/src/$unit.cpp" -o "$obj"
  fi
done
exe=$build/lmp_sinterdem
if newer "$exe" "$build/pair_sinterdem.o" "$build/main.o" "$capi_lib"; then
  echo "build.sh: linking $exe"
  $CXX $CXXFLAGS -o "$exe" "$build/main.o" "$build/pair_sinterdem.o" -llammps "$capi_lib" \
    -lpthread -ldl -lm
fi
echo "build.sh: $exe"
