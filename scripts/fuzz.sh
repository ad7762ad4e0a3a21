#!/usr/bin/env bash
# Builds the libFuzzer targets (clang, with ASan and UBSan) in build-fuzz and runs each for
# SECONDS (default 30) from the seed corpus in tests/fuzz/corpus (the scene parser also from
# assets/scenes). Fails on a crash, a sanitizer report, a leak, an input that runs past 5 s or
# one that needs more than 2 GiB. The mutation seed is FUZZ_SEED (default 1): the same seed
# makes the same inputs in the same order, so a shorter run (CI's) tries a prefix of a longer
# one made here; FUZZ_SEED=0 draws a new seed for a search beyond it.
#   scripts/fuzz.sh [SECONDS]
# A failing input is left in build-fuzz/crash-*, timeout-* or oom-*; replay it with
#   build-fuzz/tests/fuzz/fuzz_scene FILE
set -euo pipefail
if [[ ${1:-} == -h || ${1:-} == --help ]]; then sed -n 2,10p "$0" | sed 's/^# \{0,1\}//'; exit 0; fi
cd "$(dirname "$0")/.."
seconds=${1:-30}
build=${FUZZ_BUILD:-build-fuzz}
scripts/deps.sh
# -Wno-pass-failed: clang reports every `omp simd` loop it does not vectorise under the
# sanitizers (hundreds of lines per build); GCC's builds are where vectorisation is checked.
cmake -S . -B "$build" -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=RelWithDebInfo -DDEM_FUZZ=ON \
  -DDEM_BUILD_TESTS=OFF -DDEM_SANITIZER=address,undefined -DCMAKE_CXX_FLAGS=-Wno-pass-failed > /dev/null
cmake --build "$build" -j "${JOBS:-2}" --target fuzz_scene fuzz_checkpoint
# libFuzzer writes new inputs only into the first corpus folder: a scratch one per target, so
# the seed folders after it (the repository's) stay as committed.
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
for t in scene checkpoint; do
  seeds=("tests/fuzz/corpus/$t")
  [[ $t == scene ]] && seeds+=(assets/scenes)  # the shipped scenes seed the parser too
  mkdir "$work/$t"
  echo "fuzz: fuzz_$t for $seconds s" >&2
  "$build/tests/fuzz/fuzz_$t" -seed="${FUZZ_SEED:-1}" -max_total_time="$seconds" -timeout=5 -rss_limit_mb=2048 \
    -artifact_prefix="$build/" -print_final_stats=1 "$work/$t" "${seeds[@]}"
done
