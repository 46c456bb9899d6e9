#!/usr/bin/env bash
# compare_builds.sh BUILD_A BUILD_B [RECORDING]
#
# Runs the same seeded handtrack_track command with the programs of two build folders (e.g. a
# static and a shared -DBUILD_SHARED_LIBS=ON build, or two compilers) and compares what they
# wrote byte for byte: track.jsonl and track.csv hold no timings, so every byte must agree.
# With handtrack_demo in both builds, the demo's track.jsonl is compared too.
#
# RECORDING: an image-pair / TUM / NYU folder or an .oni file; without one, BUILD_A's
# handtrack_demo writes the first 12 frames of the synthetic sequence (--save-frames).
# Environment: COMPARE_FRAMES (default 12), COMPARE_THREADS (default 2), COMPARE_ISA (CPU
# kernels, default auto: both runs on this machine use the same), COMPARE_KEEP=1 keeps the
# outputs (printed at the end).
#
# Exit status: 0 identical, 1 the outputs differ (the first differing line is shown) or a run
# failed, 2 bad usage (a build folder without examples/handtrack_track).
set -euo pipefail

usage() {
  echo "usage: $0 BUILD_A BUILD_B [RECORDING]" >&2
  exit 2
}
[[ $# -eq 2 || $# -eq 3 ]] || usage
build_a=$(cd "$1" && pwd) || usage
build_b=$(cd "$2" && pwd) || usage
for b in "$build_a" "$build_b"; do
  if [[ ! -x "$b/examples/handtrack_track" ]]; then
    echo "$0: $b/examples/handtrack_track does not exist (build the handtrack_track target)" >&2
    exit 2
  fi
done
frames=${COMPARE_FRAMES:-12}
threads=${COMPARE_THREADS:-2}
isa=${COMPARE_ISA:-auto}
work=$(mktemp -d "${TMPDIR:-/tmp}/handtrack_compare_builds.XXXXXX")
if [[ "${COMPARE_KEEP:-0}" != 1 ]]; then trap 'rm -rf "$work"' EXIT; fi

linkage() {  # how a program gets libhandtrack
  # (grep without -q: -q stops reading early, and ldd killed by SIGPIPE fails the pipe)
  if ldd "$1" 2>/dev/null | grep 'libhandtrack' >/dev/null; then
    echo "shared ($(ldd "$1" | awk '/libhandtrack/ {print $3}'))"
  else
    echo "static"
  fi
}

recording=${3:-}
if [[ -z "$recording" ]]; then
  if [[ ! -x "$build_a/examples/handtrack_demo" ]]; then
    echo "$0: no RECORDING given and $build_a/examples/handtrack_demo does not exist" >&2
    exit 2
  fi
  recording="$work/recording"
  "$build_a/examples/handtrack_demo" --frames "$frames" --particles 8 --generations 3 \
    --overlay-every 0 --threads "$threads" --output "$work/demo_for_recording" \
    --save-frames "$recording" > /dev/null
fi

status=0
compare() {  # compare NAME FILE_A FILE_B
  if cmp -s "$2" "$3"; then
    echo "identical: $1 ($(wc -l < "$2") lines, $(wc -c < "$2") bytes)"
  else
    echo "DIFFERENT: $1"
    cmp "$2" "$3" || true
    diff <(tr ',' '\n' < "$2") <(tr ',' '\n' < "$3") | head -6 || true
    status=1
  fi
}

for side in a b; do
  build_var="build_$side"
  build=${!build_var}
  echo "build $side: $build, handtrack_track linked $(linkage "$build/examples/handtrack_track")"
  if ! "$build/examples/handtrack_track" --input "$recording" --output "$work/track_$side" \
    --frames "$frames" --particles 16 --generations 6 --threads "$threads" --cpu-isa "$isa" \
    --seed 1 --csv > "$work/track_$side.log" 2>&1; then
    echo "handtrack_track of build $side failed:" >&2
    cat "$work/track_$side.log" >&2
    exit 1
  fi
done
compare "handtrack_track track.jsonl" "$work/track_a/track.jsonl" "$work/track_b/track.jsonl"
compare "handtrack_track track.csv" "$work/track_a/track.csv" "$work/track_b/track.csv"

if [[ -x "$build_a/examples/handtrack_demo" && -x "$build_b/examples/handtrack_demo" ]]; then
  for side in a b; do
    build_var="build_$side"
    build=${!build_var}
    "$build/examples/handtrack_demo" --frames "$frames" --particles 16 --generations 6 \
      --threads "$threads" --overlay-every 0 --output "$work/demo_$side" > /dev/null
  done
  compare "handtrack_demo track.jsonl" "$work/demo_a/track.jsonl" "$work/demo_b/track.jsonl"
else
  echo "handtrack_demo not in both builds: not compared"
fi
if [[ "${COMPARE_KEEP:-0}" == 1 ]]; then echo "outputs kept in $work"; fi
exit $status
