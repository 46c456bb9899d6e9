#!/usr/bin/env bash
# The reliability half of CI (issue 15, docs/reliability.md). .ci/run calls it after the README's
# test command; run it yourself from the root of the clone after ./cmake/install-deps.sh:
#
#   tests/reliability/ci.sh                      # every step, as CI runs them
#   tests/reliability/ci.sh --steps asan,fuzz    # some of them
#   tests/reliability/ci.sh --fuzz-seconds 600   # the long fuzzing campaign
#
# Steps (each in its own build folder beside build/, all with clang and warnings as errors):
#   asan    build-asan: the whole suite built with AddressSanitizer + UndefinedBehaviorSanitizer
#           (halt on the first error; leak checking on except where Mesa / OpenNI2 / fakenect
#           are loaded, see tests/CMakeLists.txt) and the fuzz targets; runs the suite (ctest)
#           less the repeat runs named at asan_left_out; it replays the fuzz regression corpus.
#   fuzz    the fuzz targets of build-asan, each for --fuzz-seconds, --fuzz-jobs at a time
#           (default 4: each fuzzer gets about half a core, as in the campaign; tests/fuzz/run.sh).
#   tsan    build-tsan: ThreadSanitizer, shared libraries, without the GL and OpenNI2 drivers;
#           runs the tests that start threads (the renderer's pool, the tracker, two trackers at
#           once, the overlay drawers, the online calibration's background fit, the renderer
#           conformance suite's thread bindings).
#   shared  the same seeded handtrack_track run from build/ (static) and build-tsan (shared):
#           byte-identical track.jsonl (tests/determinism/compare_builds.sh).
#   tidy    clang-tidy with the project's .clang-tidy on every source of src/, any finding an
#           error, with the compile database of the README's build (--main-build); the examples
#           are left to the clang -Werror builds, for CI's 30 minutes.
#   abi     build-abi: the shared library with debug information (gcc, as the README builds),
#           its ABI compared with the 1.x baseline tests/abi/libhandtrack.abi.xz by abidiff
#           (tests/abi/check.sh; docs/api.md): a removed or changed symbol or type fails.
# Prints each step's wall time; exits non-zero at the first step that fails.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/../.."

steps="asan,fuzz,tsan,shared,tidy,abi"
fuzz_seconds=30
fuzz_jobs=4  # four fuzzers at a time on 2 cores, as in the 10-minute campaign
jobs=2
main_build=build

usage() {
  sed -n '2,/^set -euo/p' "${BASH_SOURCE[0]}" | sed '$d' | sed 's/^# \{0,1\}//'
}

while [[ $# -gt 0 ]]; do
  case "$1" in
    --steps) steps="$2"; shift 2 ;;
    --fuzz-seconds) fuzz_seconds="$2"; shift 2 ;;
    --fuzz-jobs) fuzz_jobs="$2"; shift 2 ;;
    --jobs) jobs="$2"; shift 2 ;;
    --main-build) main_build="$2"; shift 2 ;;
    -h | --help) usage; exit 0 ;;
    *) echo "ci.sh: unknown argument '$1' (see --help)" >&2; exit 2 ;;
  esac
done
for s in ${steps//,/ }; do
  case "${s}" in
    asan | fuzz | tsan | shared | tidy | abi) ;;
    *) echo "ci.sh: unknown step '${s}' in --steps (asan, fuzz, tsan, shared, tidy, abi)" >&2; exit 2 ;;
  esac
done
if ! [[ "${fuzz_seconds}" =~ ^[0-9]+$ ]] || [[ "${fuzz_seconds}" -lt 1 ]]; then
  echo "ci.sh: --fuzz-seconds must be a whole number of seconds >= 1, not '${fuzz_seconds}'" >&2
  exit 2
fi
want() { [[ ",${steps}," == *",$1,"* ]]; }

# clang, libFuzzer, clang-tidy, llvm-symbolizer and abigail-tools (idempotent: nothing to do when
# installed).
./cmake/install-deps.sh --with-reliability
for tool in clang clang++ clang-tidy llvm-symbolizer abidiff; do
  if ! command -v "${tool}" >/dev/null 2>&1; then
    echo "ci.sh: ${tool} not found (apt-get install clang clang-tidy libclang-rt-14-dev llvm abigail-tools, or ./cmake/install-deps.sh --with-reliability)" >&2
    exit 1
  fi
done

launcher=()
if command -v ccache >/dev/null 2>&1; then launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache); fi
# -O2 with assertions (no NDEBUG) and line tables for the sanitizers' stack traces: at -O1 a
# profile of the ASan suite showed Eigen's fixed-size products as calls (about a third of the
# samples). Unity builds (CMAKE_UNITY_BUILD: a target's sources compiled in batches of 8) for the
# two sanitizer builds, to parse the common headers once per batch; the README's gcc build
# compiles every file alone, so a missing include still fails there.
common=(-DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=Release "-DCMAKE_CXX_FLAGS_RELEASE=-O2"
        "-DCMAKE_CXX_FLAGS=-gline-tables-only" -DHANDTRACK_WERROR=ON -DCMAKE_UNITY_BUILD=ON
        -DHANDTRACK_BUILD_BENCHMARKS=OFF "${launcher[@]}")

summary=()
step() {  # step NAME COMMAND...: runs and times one step
  local name="$1"; shift
  local t0; t0=$(date +%s)
  echo "=== ci.sh: ${name} ==="
  "$@"
  local t1; t1=$(date +%s)
  summary+=("${name}: $((t1 - t0)) s")
  echo "=== ci.sh: ${name} passed in $((t1 - t0)) s ==="
}

export ASAN_OPTIONS="halt_on_error=1:abort_on_error=1:detect_stack_use_after_return=1:strict_string_checks=1"
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1"
export TSAN_OPTIONS="halt_on_error=1:second_deadlock_stack=1:suppressions=$(pwd)/tests/reliability/tsan.supp"

# Left to the ordinary build's suite, as repeats of code paths that other tests run here: the
# package tests (they install and compile a consumer), the GPU kit's script test, the
# calibration accuracy runs (ShapeCalibrator.BoundsHold / IsDeterministicAndSeeded run the
# calibrator), the pose initialiser's no-prior statistics (FollowsTheObservedBlob... runs it), the
# determinism matrix of handtrack_track (seven runs of what Examples.Track* run; every ISA's
# kernels run in the conformance suite), the scene experiment's smoke run (TrackerScenes.*,
# ObservationBuilderScenes.*, Scene.*), the calibrate example's fit (its command line and errors:
# Examples.CalibrateRejects*), the hand-over after --calibrate (a 60-frame calibration, its
# tracking accuracy) and the real SR305 frames (depth-only PNG recordings:
# Examples.TrackRunsOnADepthOnlyRecording). Without them CI fits its 30 minutes.
asan_left_out='^(package[.]|gpu_check_script$|handtrack_reproduce_shape|ShapeCalibrator[.](Recovers|Improves)'
asan_left_out+='|PoseInitializer[.]EstimatesSeededSyntheticFramesFromNoPrior$'
asan_left_out+='|ExampleFaults[.]TrackIsByteIdenticalAcrossRunsAndThreadsAndBoundedAcrossKernels$'
asan_left_out+='|handtrack_reproduce_scene_smoke$|Examples[.]CalibrateWritesAHandThatTrackLoads$'
asan_left_out+='|Examples[.]CalibrateHandsOverToTheFitWithoutLosingTheHand$'
asan_left_out+='|handtrack_track[.]realdata_sr305$)'
asan() {
  cmake -S . -B build-asan "${common[@]}" -DHANDTRACK_SANITIZE=ON -DHANDTRACK_FUZZ=ON
  cmake --build build-asan -j"${jobs}"
  ctest --test-dir build-asan --output-on-failure -j"${jobs}" -E "${asan_left_out}"
}

fuzz() {
  tests/fuzz/run.sh --build build-asan --seconds "${fuzz_seconds}" --seed 1 --jobs "${fuzz_jobs}" --out build-asan/fuzz-run
}

# The tests that start threads: the CPU renderer's pool (every test that renders with threads >
# 1, the default on this machine), the tracker, two trackers at once, the overlay drawers, the
# online calibration's background fit, the conformance suite's thread bindings.
# (handtrack_tsan_tests: test_tracker, test_renderer, test_overlay, test_online_calibration;
# tests/CMakeLists.txt).
# (test_allocations replaces operator new, which ThreadSanitizer's runtime owns: not here.)
tsan_tests=(handtrack_tsan_tests handtrack_conformance_tests)
tsan() {
  # Without the drivers: Mesa's llvmpipe threads and OpenNI2 (which unlocks a mutex it never
  # locked in its own static initialiser) are not ours and not instrumented.
  cmake -S . -B build-tsan "${common[@]}" -DHANDTRACK_TSAN=ON -DBUILD_SHARED_LIBS=ON \
    -DHANDTRACK_WITH_GL=OFF -DHANDTRACK_WITH_OPENNI2=OFF
  cmake --build build-tsan -j"${jobs}" --target "${tsan_tests[@]}" handtrack_track
  ctest --test-dir build-tsan --output-on-failure -j"${jobs}" -R '^(tsan[.]|Backends/)'
}

shared() {
  tests/determinism/compare_builds.sh "${main_build}" build-tsan
}

tidy() {
  # The library's sources (the examples, thin programs, are left to the clang -Werror builds, for
  # CI's 30 minutes), with the compile database of the README's build: one entry per source (the
  # unity builds above list their batches) and its generated headers. Headers are checked through
  # the sources (.clang-tidy's HeaderFilterRegex). Any finding fails (xargs exits non-zero).
  if [[ ! -f "${main_build}/compile_commands.json" || ! -f "${main_build}/src/generated/default_skin_model.inc" ]]; then
    echo "ci.sh: tidy needs the README's build in ${main_build}/ (run the README's test command first, or --main-build DIR)" >&2
    return 1
  fi
  local sources
  sources=$(grep -o '"file": "[^"]*"' "${main_build}/compile_commands.json" | sed 's/"file": "//; s/"$//' |
    grep -E "^$(pwd)/src/.*[.]cpp$" | sort -u)
  echo "tidy: $(wc -l <<<"${sources}") sources"
  xargs -P "${jobs}" -n 1 clang-tidy -p "${main_build}" --quiet --warnings-as-errors='*' <<<"${sources}"
}

abi() {
  tests/abi/check.sh --build build-abi
}

for s in asan fuzz tsan shared tidy abi; do
  if want "${s}"; then step "${s}" "${s}"; fi
done
printf 'ci.sh: all steps passed (%s)\n' "$(IFS=';'; echo "${summary[*]}")"
