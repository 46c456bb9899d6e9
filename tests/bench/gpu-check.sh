#!/usr/bin/env bash
# gpu-check.sh: the GL backend on a machine with an NVIDIA (or other hardware) GPU, in one go.
#
#   tests/bench/gpu-check.sh [build-dir]     # default build dir: build-gpu-check
#
# Configures and builds libhandtrack (Release, GL backend required) in a build directory of its
# own, checks that the GL renderer runs on a hardware GPU (fails loudly on llvmpipe or any other
# software rasterizer), runs the renderer conformance suite, then the benchmark with the GL
# backend at 64 particles x 25 generations with 64x64 and 128x128 tiles, and prints their JSON
# lines (the figures docs/performance.md records). Exits non-zero on the first failure.
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
source_dir="$(cd "${here}/../.." && pwd)"
build_dir="${1:-${source_dir}/build-gpu-check}"
jobs="$(nproc 2>/dev/null || echo 4)"

fail() {
  echo "gpu-check: FAILED: $*" >&2
  exit 1
}

if command -v nvidia-smi >/dev/null 2>&1; then
  nvidia-smi --query-gpu=name,driver_version,memory.total --format=csv,noheader || true
else
  echo "gpu-check: nvidia-smi not found (not an NVIDIA machine?); continuing, the renderer check decides"
fi

echo "gpu-check: configuring ${build_dir}"
cmake -S "${source_dir}" -B "${build_dir}" -DCMAKE_BUILD_TYPE=Release -DHANDTRACK_WITH_GL=ON \
  -DHANDTRACK_BUILD_TESTS=ON -DHANDTRACK_BUILD_BENCHMARKS=ON -DHANDTRACK_BUILD_EXAMPLES=OFF \
  || fail "cmake configure (is libegl-dev / libgl-dev / libglm-dev installed?)"
cmake --build "${build_dir}" -j "${jobs}" --target handtrack_conformance_tests handtrack_bench \
  || fail "build"

bench="${build_dir}/tests/bench/handtrack_bench"
tests="${build_dir}/tests/handtrack_conformance_tests"

# The GL renderer must be a hardware GPU: a tiny run prints the renderer's info() on stderr.
unset HANDTRACK_DISABLE_EGL
info="$("${bench}" --backend gl --frames 1 --generations 1 --repeats 1 \
  --reference-generations 0 2>&1 >/dev/null | sed -n 's/^renderer: //p')" \
  || fail "the GL backend could not be created"
echo "gpu-check: GL renderer: ${info}"
case "${info}" in
  *"hardware GPU"*) ;;
  *) fail "the GL renderer is not a hardware GPU (${info:-no info}); check the NVIDIA driver's EGL (libnvidia-egl / 10_nvidia.json under /usr/share/glvnd/egl_vendor.d) and that the GPU is visible (nvidia-smi)" ;;
esac
auto_info="$("${bench}" --backend auto --frames 1 --generations 1 --repeats 1 \
  --reference-generations 0 2>&1 >/dev/null | sed -n 's/^renderer: //p')"
case "${auto_info}" in
  gl:*) ;;
  *) fail "backend auto did not choose the GL backend on this GPU: ${auto_info}" ;;
esac

echo "gpu-check: conformance suite"
"${tests}" || fail "conformance tests"

results=()
for tile in 64 128; do
  echo "gpu-check: benchmark, GL backend, 64 x 25, tile ${tile}"
  line="$("${bench}" --backend gl --tile "${tile}" --particles 64 --generations 25 | tail -n 1)" \
    || fail "benchmark with tile ${tile}"
  results+=("${line}")
done
echo "gpu-check: benchmark, CPU backend, 64 x 25, tile 64 (same machine, for the ratio)"
line="$("${bench}" --backend cpu --tile 64 --no-isa-comparison | tail -n 1)" || fail "CPU benchmark"
results+=("${line}")

echo "gpu-check: OK. JSON lines (gl tile 64, gl tile 128, cpu tile 64):"
printf '%s\n' "${results[@]}"
