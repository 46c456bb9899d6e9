#!/usr/bin/env bash
# Runs the libFuzzer targets of tests/fuzz/ (docs/reliability_fuzz.md) for S seconds each, J at a
# time, each on a copy of its seed corpus (the committed corpus is never modified), and writes a
# table of what each did (executions, coverage, corpus, crashes) to the output folder.
#
#   tests/fuzz/run.sh --seconds S [--jobs J] [--build DIR] [--targets a,b] [--out DIR]
#
#   --seconds S   libFuzzer's -max_total_time per target (required)
#   --seed N      libFuzzer's -seed (default 0: a new random seed each run); CI passes 1, so that
#                 a CI run replays the same mutations rather than new ones each time
#   --jobs J      targets run at once (default 1)
#   --build DIR   the HANDTRACK_FUZZ=ON build folder holding tests/fuzz/fuzz_<name> (build-fuzz)
#   --targets     comma-separated names (default: all of tests/fuzz/CMakeLists.txt's list)
#   --out DIR     output folder (default DIR/fuzz-run): DIR/<name>/{corpus,artifacts,log.txt},
#                 DIR/summary.csv, DIR/summary.md
#
# Builds nothing. Exit status 0 when no target crashed, leaked, hung or ran out of memory; 1
# naming each reproducer otherwise; 2 for a bad command line or missing binaries.
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/../.." && pwd)"
seconds=""
seed=0
jobs=1
build="$root/build-fuzz"
targets=""
out=""

usage() { sed -n '2,18p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'; }
die() { echo "run.sh: $*" >&2; exit 2; }

while [[ $# -gt 0 ]]; do
  case "$1" in
    --seconds) seconds="${2:-}"; shift 2 ;;
    --jobs) jobs="${2:-}"; shift 2 ;;
    --seed) seed="${2:-}"; shift 2 ;;
    --build) build="${2:-}"; shift 2 ;;
    --targets) targets="${2:-}"; shift 2 ;;
    --out) out="${2:-}"; shift 2 ;;
    -h|--help) usage; exit 0 ;;
    *) die "unknown argument '$1' (see --help)" ;;
  esac
done
[[ "$seconds" =~ ^[1-9][0-9]*$ ]] || die "--seconds must be a positive whole number, got '$seconds'"
[[ "$seed" =~ ^[0-9]+$ ]] || die "--seed must be a whole number, got '$seed'"
[[ "$jobs" =~ ^[1-9][0-9]*$ ]] || die "--jobs must be a positive whole number, got '$jobs'"
build="$(cd "$build" 2>/dev/null && pwd)" || die "--build: no such folder (configure one: see below)"
out="${out:-$build/fuzz-run}"
mkdir -p "$out" && out="$(cd "$out" && pwd)"  # absolute: each run works inside its own folder

# The target list is the one CMake builds.
all=$(sed -n '/^set(HANDTRACK_FUZZ_TARGETS/,/^)/p' "$here/CMakeLists.txt" | sed '1d;$d' | tr -d ' ')
if [[ -z "$targets" ]]; then
  targets="$(echo $all | tr ' ' ',')"
fi
IFS=',' read -r -a names <<< "$targets"
missing=()
for name in "${names[@]}"; do
  grep -qx "$name" <<< "$all" || die "unknown target '$name'; the targets are: $(echo $all)"
  [[ -x "$build/tests/fuzz/fuzz_$name" ]] || missing+=("fuzz_$name")
done
if [[ ${#missing[@]} -gt 0 ]]; then
  cat >&2 <<MSG
run.sh: $build has no ${missing[*]}; build the fuzz targets first (clang, libFuzzer):
  cmake -S $root -B $build -DCMAKE_CXX_COMPILER=clang++ -DHANDTRACK_FUZZ=ON \\
        -DCMAKE_BUILD_TYPE=RelWithDebInfo -DHANDTRACK_WITH_GL=OFF -DHANDTRACK_BUILD_EXAMPLES=OFF
  cmake --build $build --target $(printf 'fuzz_%s ' "${names[@]}")
MSG
  exit 2
fi

mkdir -p "$out"

# One target: fresh copy of its corpus, libFuzzer for S seconds, then one CSV row in row.csv.
run_one() {
  local name="$1" dir="$out/$1"
  rm -rf "$dir"
  mkdir -p "$dir/corpus" "$dir/artifacts"
  cp "$here/corpus/$name/"* "$dir/corpus/"
  local args=(-max_total_time="$seconds" -seed="$seed" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1
              -artifact_prefix="$dir/artifacts/")
  [[ -f "$here/dict/$name.dict" ]] && args+=(-dict="$here/dict/$name.dict")
  case "$name" in
    oni) args+=(-detect_leaks=0) ;;  # and ASAN_OPTIONS below
    # A skin model of 4096 numbers is ~10-20 KB; images of the builder up to 96 x 96 x 7 bytes.
    skin_model_json) args+=(-max_len=65536) ;;
    observation_builder) args+=(-max_len=65536) ;;
  esac
  # OpenNI2's drivers, dlopen()ed per input, leak on their own (LeakSanitizer's report at exit
  # cannot even name them once unloaded): no leak checking for oni, as in tests/CMakeLists.txt.
  local asan="${ASAN_OPTIONS:-}"
  [[ "$name" == oni ]] && asan="${asan:+$asan:}detect_leaks=0"
  local start end status=0
  start=$(date +%s)
  (cd "$dir" && ASAN_OPTIONS="$asan" "$build/tests/fuzz/fuzz_$name" "${args[@]}" "$dir/corpus" \
    > "$dir/log.txt" 2>&1) || status=$?
  end=$(date +%s)
  local log="$dir/log.txt"
  local execs rate cov ft last crashes reproducers
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -1)
  last=$(grep -E '^#[0-9]+' "$log" | grep ' cov: ' | tail -1 || true)
  cov=$(sed -n 's/.* cov: \([0-9]*\).*/\1/p' <<< "$last")
  ft=$(sed -n 's/.* ft: \([0-9]*\).*/\1/p' <<< "$last")
  crashes=$(find "$dir/artifacts" -type f | wc -l)
  reproducers=$(find "$dir/artifacts" -type f | sort | tr '\n' ' ')
  if [[ $status -ne 0 && $crashes -eq 0 ]]; then
    crashes=1
    reproducers="(exit status $status, no reproducer written: see $log)"
  fi
  echo "$name,$((end - start)),${execs:-0},${rate:-0},${cov:-0},${ft:-0},$(find "$dir/corpus" -type f | wc -l),$crashes,$reproducers" \
    > "$dir/row.csv"
  echo "run.sh: $name done ($((end - start)) s, ${execs:-0} executions, $crashes crashes)" >&2
}

echo "run.sh: ${#names[@]} targets, $seconds s each, $jobs at a time, into $out" >&2
running=0
for name in "${names[@]}"; do
  run_one "$name" &
  running=$((running + 1))
  if [[ $running -ge $jobs ]]; then
    wait -n || true
    running=$((running - 1))
  fi
done
wait || true

csv="$out/summary.csv"
md="$out/summary.md"
echo "target,seconds,executions,exec_per_s,cov,ft,corpus,crashes,reproducers" > "$csv"
for name in "${names[@]}"; do
  if [[ -f "$out/$name/row.csv" ]]; then
    cat "$out/$name/row.csv" >> "$csv"
  else
    echo "$name,0,0,0,0,0,0,1,(the run did not finish: see $out/$name/log.txt)" >> "$csv"
  fi
done
{
  echo "| target | seconds | executions | exec/s | cov | ft | corpus | crashes |"
  echo "| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: |"
  tail -n +2 "$csv" | while IFS=',' read -r n s e r c f k x rest; do
    echo "| $n | $s | $e | $r | $c | $f | $k | $x |"
  done
} > "$md"
column -s, -t < <(cut -d, -f1-8 "$csv")

failed=0
while IFS=',' read -r n s e r c f k x rest; do
  if [[ "$x" != "0" ]]; then
    echo "run.sh: $n crashed, leaked, hung or ran out of memory: $rest" >&2
    failed=1
  fi
done < <(tail -n +2 "$csv")
echo "run.sh: table in $csv and $md" >&2
exit $failed
