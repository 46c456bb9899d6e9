#!/usr/bin/env bash
# Installs the Debian 12 packages that libhandtrack needs to build, test and run its examples.
#
#   ./cmake/install-deps.sh                     # build, test and example dependencies, sensors included
#   ./cmake/install-deps.sh --with-reliability  # and clang, libFuzzer, clang-tidy, llvm-symbolizer, abidiff
#                                               # (tests/reliability/ci.sh: sanitizers, fuzzing, tidy)
#
# The sensor libraries (OpenNI2, libfreenect and its fakenect replay) are installed too: the
# .oni reader and the live examples are built and tested against them. --with-sensors is
# accepted for compatibility and changes nothing.
#
# Idempotent and non-interactive: when every package is already installed it does nothing (no
# apt-get at all), so reruns are fast. Runs as root, or through sudo when that exists.
set -euo pipefail

packages=(
  build-essential cmake pkg-config git
  libeigen3-dev libopencv-dev libglm-dev
  libegl-dev libgl-dev libegl-mesa0 libgl1-mesa-dri glslang-tools
  libgtest-dev libgmock-dev libbenchmark-dev
  libcli11-dev nlohmann-json3-dev
  gnuplot-nox python3-matplotlib
  libopenni2-dev libfreenect-dev libfreenect-bin
)

reliability_packages=(clang clang-tidy libclang-rt-14-dev llvm abigail-tools)

usage() {
  echo "usage: $0 [--with-sensors] [--with-reliability]" >&2
}

for arg in "$@"; do
  case "${arg}" in
    --with-sensors) ;;
    --with-reliability) packages+=("${reliability_packages[@]}") ;;
    -h | --help) usage; exit 0 ;;
    *) usage; exit 2 ;;
  esac
done

missing=()
for pkg in "${packages[@]}"; do
  status="$(dpkg-query -W -f='${Status}' "${pkg}" 2>/dev/null || true)"
  if [[ "${status}" != "install ok installed" ]]; then
    missing+=("${pkg}")
  fi
done

if [[ ${#missing[@]} -eq 0 ]]; then
  echo "install-deps: all ${#packages[@]} packages already installed"
  exit 0
fi

sudo_cmd=()
if [[ "$(id -u)" -ne 0 ]]; then
  if command -v sudo >/dev/null 2>&1; then
    sudo_cmd=(sudo)
  else
    echo "install-deps: must run as root (or with sudo available) to install: ${missing[*]}" >&2
    exit 1
  fi
fi

echo "install-deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
"${sudo_cmd[@]}" env DEBIAN_FRONTEND=noninteractive apt-get update
"${sudo_cmd[@]}" env DEBIAN_FRONTEND=noninteractive \
  apt-get install -y --no-install-recommends "${missing[@]}"
