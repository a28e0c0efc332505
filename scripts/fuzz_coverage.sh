#!/usr/bin/env bash
# Line coverage of each parser under its fuzz target's corpus (build-fuzz/corpus/TARGET, the
# seeds and past findings): builds the targets again with clang's source-based coverage into
# build-fuzz-cov/, replays every corpus file once (-runs=0) and counts the lines of the parser's
# own functions (the table in tests/fuzz/parser_functions.txt), not of whole files, which also
# hold writers and other readers. Run scripts/fuzz.sh first: it builds the corpus.
# Inputs that the fuzzer set aside as hangs are not in the corpus.
# Usage: scripts/fuzz_coverage.sh [TARGET...]
set -euo pipefail
cd "$(dirname "$0")/.."
if [[ ! -f build-fuzz-cov/build.ninja ]]; then
  CC=clang CXX=clang++ cmake -S . -B build-fuzz-cov -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DHG_FUZZ=ON -DHG_WERROR=OFF -DHG_BUILD_BENCH=OFF -DBUILD_TESTING=OFF \
    -DCMAKE_CXX_FLAGS="-fprofile-instr-generate -fcoverage-mapping" \
    -DCMAKE_EXE_LINKER_FLAGS="-fprofile-instr-generate" -DCMAKE_SHARED_LINKER_FLAGS="-fprofile-instr-generate" >/dev/null
fi
cmake --build build-fuzz-cov --target hg_fuzz --parallel "$(nproc)" >/dev/null
targets=("$@")
((${#targets[@]})) || targets=(camera_yaml scene_json joints_csv capsules_csv png mesh static_occlusion cache_entry)
export ASAN_OPTIONS=detect_leaks=0
for t in "${targets[@]}"; do
  bin=build-fuzz-cov/tests/fuzz/fuzz_$t
  dirs=(build-fuzz/corpus/$t build-fuzz/seeds/$t)
  # Not the regressions: some hang OpenCV's parser, and a killed replay writes no profile.
  rm -rf build-fuzz-cov/$t.profraw build-fuzz-cov/prof-$t && mkdir -p build-fuzz-cov/prof-$t
  if [[ $t == camera_yaml ]]; then
    # One process per input, each under a time limit: the corpus holds inputs that hang
    # OpenCV's parser when slowed by instrumentation, and a killed process writes no profile.
    find "${dirs[@]}" -type f -print0 | xargs -0 -P "$(nproc)" -n 1 sh -c \
      'LLVM_PROFILE_FILE=build-fuzz-cov/prof-'$t'/%p.profraw timeout 5 "$0" -runs=1 "$1" >/dev/null 2>&1 || true' "$bin"
  else
    LLVM_PROFILE_FILE=build-fuzz-cov/prof-$t/all.profraw "$bin" -runs=0 -timeout=20 "${dirs[@]}" >/dev/null 2>&1 || true
  fi
  llvm-profdata merge -sparse build-fuzz-cov/prof-$t/*.profraw -o build-fuzz-cov/$t.profdata
  # The engine is a shared library: name it as a second object so its functions are counted.
  llvm-cov report -show-functions -Xdemangler=c++filt -instr-profile=build-fuzz-cov/$t.profdata "$bin" \
    -object build-fuzz-cov/lib/libhg_engine.so $(awk -v t="$t" '$1 == t {print $2}' tests/fuzz/parser_functions.txt | sort -u) \
    >build-fuzz-cov/$t.report.txt 2>/dev/null || true
  python3 - "$t" build-fuzz-cov/$t.report.txt tests/fuzz/parser_functions.txt <<'PY'
import re, sys
target, report, table = sys.argv[1:]
pats = [re.compile(l.split(None, 2)[2].strip()) for l in open(table)
        if l.strip() and not l.startswith('#') and l.split()[0] == target]
lines = missed = 0
funcs = 0
for row in open(report):
    cols = row.split()
    # Name, then Regions Miss Cover Lines Miss Cover Branches Miss Cover
    if len(cols) < 10 or not cols[-1].endswith('%') or not cols[-6].isdigit():
        continue
    name = re.sub(r'^[\w.-]+\.cpp:', '', row.rsplit(None, 9)[0].strip())
    if not any(p.search(name) for p in pats):
        continue
    lines += int(cols[-6])
    missed += int(cols[-5])
    funcs += 1
pct = 100.0 * (lines - missed) / lines if lines else 0.0
print(f"coverage {target}: {lines - missed}/{lines} lines in {funcs} parser functions ({pct:.1f} %)")
PY
done
