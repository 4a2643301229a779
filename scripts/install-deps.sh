#!/usr/bin/env bash
# Installs skelsym's build and test dependencies from Debian's packages (Debian 12).
# --no-install-recommends: libopenmesh-dev would otherwise pull OpenSceneGraph/GL and Qt.
set -euo pipefail
packages=(
  cmake make g++ pkg-config
  libcgal-dev libgmp-dev libmpfr-dev libboost-dev  # CGAL (header-only) and its number types
  libeigen3-dev          # linear algebra (public headers)
  libopenmesh-dev        # decimation of large meshes
  libnanoflann-dev       # k-d trees
  libsuitesparse-dev libopenblas-dev  # CHOLMOD + an optimized BLAS: the deformation's factorization (README)
  libcli11-dev           # command-line parsing (tools)
  nlohmann-json3-dev     # JSON reports and skeleton files
  catch2                 # tests (Catch2 v2)
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
