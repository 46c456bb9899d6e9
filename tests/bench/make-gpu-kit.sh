#!/usr/bin/env bash
# make-gpu-kit.sh: builds, on this (Debian) machine, what tests/bench/gpu-check.sh needs to run
# on a GPU machine that has no compiler packages, no Eigen / OpenCV / GLM / GoogleTest and no
# network (the lent NVIDIA machines: a CUDA image with the driver, nothing to install from).
#
#   tests/bench/make-gpu-kit.sh [kit-dir]      # default: .gpu-kit in the source tree (ignored)
#
# The kit holds the conformance suite and the benchmark, built in Release with the GL backend
# and linked with static libstdc++ / libgcc, so they need only glibc >= 2.34 and libEGL; glvnd's
# libEGL.so.1 and libGLdispatch.so.0 from this machine go with them for a GPU machine whose
# image lacks them (the NVIDIA driver ships only its vendor library, libEGL_nvidia.so.0).
# MANIFEST.txt says which commit and machine built it and what each binary links.
#
# Then, with the kit carried to the GPU machine:   tests/bench/gpu-check.sh --kit .gpu-kit
# Here, to check the kit and the script themselves on llvmpipe (no GPU figures):
#   tests/bench/gpu-check.sh --kit .gpu-kit --allow-software
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
source_dir="$(cd "${here}/../.." && pwd)"
kit="${1:-${source_dir}/.gpu-kit}"
build_dir="${HANDTRACK_KIT_BUILD_DIR:-${source_dir}/build-gpu-kit}"
jobs="$(nproc 2>/dev/null || echo 2)"

fail() {
  echo "make-gpu-kit: FAILED: $*" >&2
  exit 1
}

echo "make-gpu-kit: configuring ${build_dir}"
mkdir -p "${build_dir}"
cmake -S "${source_dir}" -B "${build_dir}" -DCMAKE_BUILD_TYPE=Release -DHANDTRACK_WITH_GL=ON \
  -DHANDTRACK_BUILD_TESTS=ON -DHANDTRACK_BUILD_BENCHMARKS=ON -DHANDTRACK_BUILD_EXAMPLES=OFF \
  -DHANDTRACK_INSTALL=OFF "-DCMAKE_EXE_LINKER_FLAGS=-static-libstdc++ -static-libgcc" \
  >"${build_dir}/configure.log" 2>&1 \
  || { cat "${build_dir}/configure.log" >&2; fail "cmake configure (cmake/install-deps.sh installs what it needs)"; }
echo "make-gpu-kit: building handtrack_conformance_tests and handtrack_bench (${jobs} jobs)"
cmake --build "${build_dir}" -j "${jobs}" --target handtrack_conformance_tests handtrack_bench \
  || fail "build"

rm -rf "${kit}"
mkdir -p "${kit}/bin" "${kit}/lib"
cp "${build_dir}/tests/handtrack_conformance_tests" "${build_dir}/tests/bench/handtrack_bench" \
  "${kit}/bin/"

# The binaries may link only these; anything else would be missing on the GPU machine.
allowed='^(linux-vdso\.so\.1|libEGL\.so\.1|libGLdispatch\.so\.0|libm\.so\.6|libc\.so\.6|ld-linux-x86-64\.so\.2|/lib64/ld-linux-x86-64\.so\.2)$'
for bin in "${kit}"/bin/*; do
  while read -r lib; do
    [[ "${lib}" =~ ${allowed} ]] || fail "$(basename "${bin}") links ${lib}, which the kit does not carry"
  done < <(ldd "${bin}" | awk '{print $1}')
done

# glvnd's dispatch libraries, for a machine that has the vendor library but not them.
for name in libEGL.so.1 libGLdispatch.so.0; do
  path="$(ldconfig -p | awk -v n="${name}" '$1 == n && /x86-64/ {print $NF; exit}')"
  [[ -n "${path}" ]] || fail "${name} not found here (apt-get install libegl1)"
  cp -L "${path}" "${kit}/lib/${name}"
done

glibc_needed="$(objdump -T "${kit}"/bin/* | grep -o 'GLIBC_[0-9.]*' | sort -uV | tail -n 1)"
{
  echo "libhandtrack GPU kit"
  echo "commit: $(git -C "${source_dir}" rev-parse HEAD 2>/dev/null || echo unknown)$(git -C "${source_dir}" diff --quiet HEAD 2>/dev/null || echo ' (with uncommitted changes)')"
  echo "built: $(date -u +%Y-%m-%dT%H:%M:%SZ) on $(. /etc/os-release && echo "${PRETTY_NAME}"), $(uname -m)"
  echo "needs: ${glibc_needed} or newer, an EGL vendor library (the GPU driver's)"
  for bin in "${kit}"/bin/*; do
    echo "$(basename "${bin}"): $(ldd "${bin}" | awk '{print $1}' | tr '\n' ' ')"
  done
  echo "lib/: $(cd "${kit}/lib" && ls | tr '\n' ' ')(glvnd, used only when the machine has no libEGL.so.1, or with --kit-egl)"
} >"${kit}/MANIFEST.txt"
cat "${kit}/MANIFEST.txt"
echo "make-gpu-kit: OK: ${kit} ($(du -sh "${kit}" | cut -f1))"
