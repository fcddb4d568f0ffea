#!/usr/bin/env bash
# Installs the Debian 12 packages shellsound needs (run as root on a fresh machine; a no-op when
# everything is there). The list is the single source of truth for the project's dependencies.
set -euo pipefail
packages=(
  build-essential cmake pkg-config ccache lld git
  libeigen3-dev libspectra-dev libsuitesparse-dev
  libopenblas0-pthread libopenblas-pthread-dev   # the reference BLAS makes sparse factorizations 3-4x slower
  libgmsh-dev
  libhdf5-openmpi-dev                            # the HDF5 that deal.II links (never the serial one too)
  libdeal.ii-dev libmumps-dev libmetis-dev
  libfftw3-dev libsndfile1-dev libbullet-dev libpng-dev libcairo2-dev   # cairo: the studies' plots
  chromium                                       # the report page's test plays every WAV headless
  libcli11-dev nlohmann-json3-dev libspdlog-dev libssl-dev   # libssl: SHA-256 of modal models
  openmpi-bin                                    # mpirun -np N shellsound transfer ...
  libgtest-dev libgmock-dev libbenchmark-dev
  python3-numpy python3-scipy python3-h5py       # docs/file-formats.md h5py examples and the reference checks
  python3-jsonschema                             # the example scenes against docs/scene.schema.json (a test)
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "setup: installing ${#missing[@]} Debian packages: ${missing[*]}"
  SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  $SUDO apt-get update -q
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
fi
