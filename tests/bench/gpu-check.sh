#!/usr/bin/env bash
# gpu-check.sh: the GL backend on a machine with an NVIDIA (or other hardware) GPU, in one go.
#
#   tests/bench/gpu-check.sh [--kit DIR [--kit-egl] | --build-dir DIR] [--json FILE]
#                            [--allow-software]
#
#   --kit DIR         run the binaries of a kit made by tests/bench/make-gpu-kit.sh (for GPU
#                     machines without the build dependencies: the lent NVIDIA machines);
#   --kit-egl         use the kit's glvnd libEGL even where the machine has one;
#   --build-dir DIR   otherwise configure and build here (Release, GL backend required) in DIR
#                     (default: build-gpu-check in the source tree);
#   --json FILE       also write the JSON lines to FILE;
#   --allow-software  run on a software rasterizer too, with few frames: checks the script and
#                     the kit on llvmpipe; its figures are not GPU figures and say so.
#
# Checks that the GL renderer runs on a hardware GPU (fails loudly on llvmpipe or any other
# software rasterizer unless --allow-software), that backend auto chooses it, runs the renderer
# conformance suite, then the benchmark with the GL backend at 64 particles x 25 generations with
# 64x64 and 128x128 tiles (each also timed with a context binding per call), the fixed cost of a
# generation (1 hypothesis, 8x8 tile), instanced meshes of 16 and 32 segments instead of the
# impostors, the whole tracking loop on the GL backend, and the CPU backend on the same machine,
# and prints their JSON lines
# (the figures docs/performance.md records), each also appended to --json as soon as it is
# measured. Without a hardware GPU it stops at once (printing what it found of the driver's EGL);
# after that a failing or hanging step (each has a time limit) is reported and the others still
# run, and the script exits non-zero at the end if any failed. HANDTRACK_NVIDIA_ROOT names the
# driver's folder where it is not /usr/local/nvidia.
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
source_dir="$(cd "${here}/../.." && pwd)"
kit=""
build_dir="${source_dir}/build-gpu-check"
json_file=""
allow_software=0
kit_egl=0
while [[ $# -gt 0 ]]; do
  case "$1" in
    --kit) kit="${2:?--kit needs a directory}"; shift 2 ;;
    --build-dir) build_dir="${2:?--build-dir needs a directory}"; shift 2 ;;
    --json) json_file="${2:?--json needs a file}"; shift 2 ;;
    --allow-software) allow_software=1; shift ;;
    --kit-egl) kit_egl=1; shift ;;
    -h|--help) sed -n '2,20p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "gpu-check: unknown argument '$1' (see --help)" >&2; exit 2 ;;
  esac
done

fail() {
  echo "gpu-check: FAILED: $*" >&2
  exit 1
}
start=$(date +%s)
step() { echo "gpu-check: [$(( $(date +%s) - start )) s] $*"; }
# The linker cache, read once (grep -q on `ldconfig -p` can kill it with SIGPIPE mid-output,
# which pipefail turns into a false "not found").
ld_cache="$(ldconfig -p 2>/dev/null || true)"
# What this machine has of EGL, for a failure message that can be acted on without another run.
egl_diagnostics() {
  echo "gpu-check: diagnostics: LD_LIBRARY_PATH=${LD_LIBRARY_PATH:-} __EGL_VENDOR_LIBRARY_FILENAMES=${__EGL_VENDOR_LIBRARY_FILENAMES:-}"
  echo "gpu-check: diagnostics: EGL in the linker cache: $(grep -i egl <<<"${ld_cache}" | awk '{print $1}' | sort -u | tr '\n' ' ')"
  echo "gpu-check: diagnostics: vendor files: $(ls /usr/share/glvnd/egl_vendor.d /etc/glvnd/egl_vendor.d "${nvidia_root}/share/glvnd/egl_vendor.d" 2>/dev/null | tr '\n' ' ')"
  echo "gpu-check: diagnostics: ${nvidia_root}: $(ls "${nvidia_root}" "${nvidia_root}/lib64" 2>/dev/null | grep -i -E 'egl|^lib|^bin|^share' | tr '\n' ' ')"
  ls -l /dev/nvidia* 2>/dev/null | sed 's/^/gpu-check: diagnostics: /' || true
}

if command -v nvidia-smi >/dev/null 2>&1; then
  nvidia-smi --query-gpu=name,driver_version,memory.total --format=csv,noheader || true
else
  echo "gpu-check: nvidia-smi not found (not an NVIDIA machine?); continuing, the renderer check decides"
fi

# The NVIDIA driver's EGL: glvnd finds vendor libraries through JSON files. Images that mount the
# driver under /usr/local/nvidia (containers, the lent machines) keep the file and the libraries
# there, outside the default search paths.
nvidia_root="${HANDTRACK_NVIDIA_ROOT:-/usr/local/nvidia}"
if [[ -z "${__EGL_VENDOR_LIBRARY_FILENAMES:-}" && -z "${__EGL_VENDOR_LIBRARY_DIRS:-}" ]] &&
   ! ls /usr/share/glvnd/egl_vendor.d/*nvidia*.json /etc/glvnd/egl_vendor.d/*nvidia*.json >/dev/null 2>&1 &&
   [[ -f "${nvidia_root}/share/glvnd/egl_vendor.d/10_nvidia.json" ]]; then
  export __EGL_VENDOR_LIBRARY_FILENAMES="${nvidia_root}/share/glvnd/egl_vendor.d/10_nvidia.json"
  echo "gpu-check: EGL vendor file: ${__EGL_VENDOR_LIBRARY_FILENAMES}"
fi
for d in "${nvidia_root}/lib64" "${nvidia_root}/lib"; do
  if [[ -d "${d}" ]] && ! grep -q "${d}/libEGL_nvidia" <<<"${ld_cache}"; then
    export LD_LIBRARY_PATH="${d}${LD_LIBRARY_PATH:+:${LD_LIBRARY_PATH}}"
  fi
done

if [[ -n "${kit}" ]]; then
  kit="$(cd "${kit}" && pwd)" || fail "no kit at ${kit} (make it with tests/bench/make-gpu-kit.sh)"
  [[ -f "${kit}/MANIFEST.txt" ]] || fail "${kit} is not a kit (no MANIFEST.txt)"
  sed 's/^/gpu-check: kit: /' "${kit}/MANIFEST.txt"
  bench="${kit}/bin/handtrack_bench"
  tests="${kit}/bin/handtrack_conformance_tests"
  needed="$(sed -n 's/^needs: GLIBC_\([0-9.]*\).*/\1/p' "${kit}/MANIFEST.txt")"
  have="$(getconf GNU_LIBC_VERSION 2>/dev/null | awk '{print $2}')"
  if [[ -n "${needed}" && -n "${have}" ]] &&
     [[ "$(printf '%s\n%s\n' "${needed}" "${have}" | sort -V | head -n 1)" != "${needed}" ]]; then
    fail "the kit needs glibc ${needed}, this machine has ${have}: build here instead (--build-dir) or make the kit on an older system"
  fi
  if [[ ${kit_egl} -eq 0 ]] && grep -q 'libEGL\.so\.1 ' <<<"${ld_cache}"; then
    echo "gpu-check: libEGL.so.1: this machine's"
  else
    export LD_LIBRARY_PATH="${kit}/lib${LD_LIBRARY_PATH:+:${LD_LIBRARY_PATH}}"
    echo "gpu-check: libEGL.so.1: the kit's ($([[ ${kit_egl} -eq 1 ]] && echo "--kit-egl" || echo "this machine has none"))"
  fi
else
  step "configuring ${build_dir}"
  jobs="$(nproc 2>/dev/null || echo 4)"
  cmake -S "${source_dir}" -B "${build_dir}" -DCMAKE_BUILD_TYPE=Release -DHANDTRACK_WITH_GL=ON \
    -DHANDTRACK_BUILD_TESTS=ON -DHANDTRACK_BUILD_BENCHMARKS=ON -DHANDTRACK_BUILD_EXAMPLES=OFF \
    || fail "cmake configure (the build needs cmake/install-deps.sh's packages; on a machine without them, make a kit elsewhere: tests/bench/make-gpu-kit.sh, then --kit)"
  cmake --build "${build_dir}" -j "${jobs}" --target handtrack_conformance_tests handtrack_bench \
    || fail "build"
  bench="${build_dir}/tests/bench/handtrack_bench"
  tests="${build_dir}/tests/handtrack_conformance_tests"
fi
[[ -x "${bench}" && -x "${tests}" ]] || fail "missing ${bench} or ${tests}"

# Software rasterizers take minutes for the full benchmark: the script check uses few frames.
# Time limits per step: a GPU run of any step takes seconds.
if [[ ${allow_software} -eq 1 ]]; then
  frames=(--frames 2 --repeats 1)
  track_frames=(--frames 4)
  mesh_segments=(8)
  limit=240
else
  frames=()
  track_frames=(--frames 360)
  mesh_segments=(16 32)
  limit=150
fi
if [[ -n "${json_file}" ]]; then : >"${json_file}"; fi

# The GL renderer must be a hardware GPU: a tiny run prints the renderer's info() on stderr.
unset HANDTRACK_DISABLE_EGL
step "creating the GL renderer"
probe="$(timeout 120 "${bench}" --backend gl --frames 1 --generations 1 --repeats 1 \
  --reference-generations 0 2>&1 >/dev/null)" \
  || { egl_diagnostics; fail "the GL backend could not be created: ${probe}"; }
info="$(sed -n 's/^renderer: //p' <<<"${probe}")"
echo "gpu-check: GL renderer: ${info}"
case "${info}" in
  *"hardware GPU"*) ;;
  *)
    if [[ ${allow_software} -eq 1 ]]; then
      echo "gpu-check: NOT A GPU: --allow-software given, the figures below are a software rasterizer's"
    else
      egl_diagnostics
      fail "the GL renderer is not a hardware GPU (${info:-no info}); check the NVIDIA driver's EGL (libEGL_nvidia.so.0, its 10_nvidia.json under /usr/share/glvnd/egl_vendor.d or __EGL_VENDOR_LIBRARY_FILENAMES) and that the GPU is visible (nvidia-smi)"
    fi
    ;;
esac
# From here on a failing step is recorded and the others still run.
failures=()
failed() {
  echo "gpu-check: FAILED: $*" >&2
  failures+=("$*")
}
auto_probe="$(timeout 120 "${bench}" --backend auto --frames 1 --generations 1 --repeats 1 \
  --reference-generations 0 2>&1 >/dev/null)" || failed "backend auto could not run: ${auto_probe}"
auto_info="$(sed -n 's/^renderer: //p' <<<"${auto_probe}")"
echo "gpu-check: backend auto: ${auto_info}"
case "${auto_info}" in
  gl:*) ;;
  *) [[ ${allow_software} -eq 1 ]] || failed "backend auto did not choose the GL backend on this GPU: ${auto_info}" ;;
esac

step "conformance suite"
timeout "${limit}" "${tests}" --gtest_brief=1 || failed "conformance tests (exit $?)"

# Runs the benchmark with the given arguments, shows its table and keeps its JSON line.
results=()
scratch="$(mktemp)"
trap 'rm -f "${scratch}"' EXIT
bench_run() {
  local rc=0
  timeout "${limit}" "${bench}" "$@" >"${scratch}" || rc=$?
  cat "${scratch}"
  if [[ ${rc} -ne 0 ]]; then
    [[ ${rc} -eq 124 ]] && echo "gpu-check: timed out after ${limit} s" >&2
    return 1
  fi
  results+=("$(tail -n 1 "${scratch}")")
  if [[ -n "${json_file}" ]]; then tail -n 1 "${scratch}" >>"${json_file}"; fi
}

for tile in 64 128; do
  step "benchmark, GL backend, 64 x 25, tile ${tile}"
  bench_run --backend gl --tile "${tile}" --particles 64 --generations 25 \
    --reference-generations 0 "${frames[@]}" || failed "benchmark with tile ${tile}"
done
# What a generation costs the GL path beyond its pixels: one hypothesis of an 8x8 tile per
# generation is the fixed cost of a score() call (upload, draw, dispatch, read-back round trip).
step "benchmark, GL backend, 1 x 25 at tile 8 (the fixed cost of a generation)"
bench_run --backend gl --tile 8 --particles 1 --generations 25 --reference-generations 0 \
  "${frames[@]}" || failed "benchmark of the fixed cost"
# The paper's instanced meshes against the impostors, on the same GPU (docs/performance.md has
# llvmpipe's comparison): speed, and the depth error against the CPU backend in the JSON line.
for segments in "${mesh_segments[@]}"; do
  step "benchmark, GL backend with meshes of ${segments} segments, 64 x 25, tile 64"
  bench_run --backend gl --gl-geometry meshes --gl-mesh-segments "${segments}" --tile 64 \
    --particles 64 --generations 25 --reference-generations 0 "${frames[@]}" \
    || failed "benchmark with meshes of ${segments} segments"
done
step "tracking loop, GL backend, 64 x 25, tile 64"
bench_run --mode track --backend gl "${track_frames[@]}" || failed "tracking loop on the GL backend"
step "benchmark, CPU backend, 64 x 25, tile 64 (same machine, for the ratio)"
bench_run --backend cpu --tile 64 --no-isa-comparison "${frames[@]}" || failed "CPU benchmark"

step "JSON lines (gl tile 64, gl tile 128, gl 1 hypothesis at tile 8, gl meshes of ${mesh_segments[*]} segments, gl track, cpu tile 64; failed steps have none):"
printf '%s\n' "${results[@]}"
if [[ ${allow_software} -eq 1 && "${info}" != *"hardware GPU"* ]]; then
  echo "gpu-check: (software rasterizer: these are not GPU figures)"
fi
if [[ ${#failures[@]} -gt 0 ]]; then
  echo "gpu-check: FAILED: ${#failures[@]} step(s):" >&2
  printf 'gpu-check:   %s\n' "${failures[@]}" >&2
  exit 1
fi
step "OK"
