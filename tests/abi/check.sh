#!/usr/bin/env bash
# The ABI/API check of libhandtrack 1.x (docs/api.md): builds the shared library with debug
# information, describes its public ABI with abidw (the exported symbols of namespace handtrack
# and the types of include/handtrack/ they use; tests/abi/public.supp) and compares it with the
# committed baseline tests/abi/libhandtrack.abi.xz (xz-compressed abixml, ~0.23 MB for ~6.8).
#
#   tests/abi/check.sh              # compare (CI: tests/reliability/ci.sh, step abi)
#   tests/abi/check.sh --update     # write a new baseline (only at a major version, or when a
#                                   # reviewed, compatible addition is to become the new floor)
#   tests/abi/check.sh --build DIR  # build folder (default build-abi)
#
# Fails when a symbol of the baseline is gone or a type or function the baseline has changed
# (size, layout, parameters, vtable): both break programs linked against an earlier 1.x.
# Added functions and types are allowed (a minor release) and listed. Needs abigail-tools
# (./cmake/install-deps.sh --with-reliability).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/../.."

build=build-abi
update=0
while [[ $# -gt 0 ]]; do
  case "$1" in
    --update) update=1; shift ;;
    --build) build="$2"; shift 2 ;;
    -h | --help) sed -n '2,/^set -euo/p' "${BASH_SOURCE[0]}" | sed '$d' | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "abi/check.sh: unknown argument '$1' (see --help)" >&2; exit 2 ;;
  esac
done
for tool in abidw abidiff; do
  if ! command -v "${tool}" >/dev/null 2>&1; then
    echo "abi/check.sh: ${tool} not found (apt-get install abigail-tools, or ./cmake/install-deps.sh --with-reliability)" >&2
    exit 1
  fi
done

baseline=tests/abi/libhandtrack.abi.xz
launcher=()
if command -v ccache >/dev/null 2>&1; then launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache); fi
# The library alone, shared, with full debug information (the types abidw reads) and without
# optimisation (nothing of the ABI depends on it), in unity batches for time.
cmake -S . -B "${build}" -DCMAKE_BUILD_TYPE=Debug -DBUILD_SHARED_LIBS=ON -DCMAKE_UNITY_BUILD=ON \
  -DHANDTRACK_BUILD_TESTS=OFF -DHANDTRACK_BUILD_EXAMPLES=OFF -DHANDTRACK_BUILD_BENCHMARKS=OFF \
  "${launcher[@]}" >/dev/null
cmake --build "${build}" -j2 --target handtrack
library=$(find "${build}" -name 'libhandtrack.so.*.*' -type f | head -n 1)
if [[ -z "${library}" ]]; then
  echo "abi/check.sh: no libhandtrack.so.X.Y.Z under ${build}/" >&2
  exit 1
fi
# Public headers: the sources' and the generated ones (export.hpp, version.hpp).
headers=(--headers-dir include)
generated=$(find "${build}" -path '*/include/handtrack/export.hpp' -printf '%h\n' | head -n 1)
if [[ -n "${generated}" ]]; then headers+=(--headers-dir "$(dirname "$(dirname "${generated}")")"); fi
current="${build}/libhandtrack.abi"
abidw "${headers[@]}" --drop-private-types --no-corpus-path --no-comp-dir-path --no-show-locs \
  --suppressions tests/abi/public.supp --out-file "${current}" "${library}"

if [[ "${update}" == 1 ]]; then
  xz -9 -c "${current}" >"${baseline}"
  echo "abi/check.sh: wrote ${baseline} from $(basename "${library}") ($(grep -c '<function-decl' "${current}") functions)"
  exit 0
fi
if [[ ! -f "${baseline}" ]]; then
  echo "abi/check.sh: no baseline ${baseline} (write one with --update)" >&2
  exit 1
fi
reference="${build}/baseline.abi"
xz -d -c "${baseline}" >"${reference}"
# abidiff's exit status is a bit field: 1 error, 2 usage, 4 ABI change, 8 incompatible change.
# With --no-added-syms, additions are not changes; anything else that changed fails.
set +e
# Standard-library template instances the library happens to export are not compared
# (tests/abi/diff.supp).
abidiff --no-added-syms --suppressions tests/abi/diff.supp "${reference}" "${current}" \
  >"${build}/abidiff.txt"
status=$?
set -e
additions=$(abidiff --suppressions tests/abi/diff.supp "${reference}" "${current}" |
  grep -E '^[[:space:]]*\[A\]' || true)
if [[ "${status}" -ne 0 ]]; then
  cat "${build}/abidiff.txt"
  echo "abi/check.sh: the ABI of $(basename "${library}") differs from ${baseline} (abidiff status ${status})." >&2
  echo "  A change that removes or alters what 1.x programs use needs a new major version (docs/api.md)." >&2
  exit 1
fi
if [[ -n "${additions}" ]]; then
  echo "abi/check.sh: compatible additions since the baseline:"
  echo "${additions}"
fi
echo "abi/check.sh: $(basename "${library}") keeps the ABI of ${baseline}"
