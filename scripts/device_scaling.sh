#!/bin/sh
# Thread scaling beyond this machine's cores, measured on another (bare) machine.
#
#   scripts/device_scaling.sh stage [DIR]   build a portable x86-64-v4 dem-bench here (build-v4/)
#                                           and copy it into DIR (default build-device) with the
#                                           shared libraries and loader it needs, plus run.sh
#   DIR/run.sh [N...]                       on the other machine: 1..16 threads (up to nproc),
#                                           frictionless and friction 0.5; prints JSON lines and
#                                           writes them to ${OUT:-.}/scaling.txt
#
# OMP_WAIT_POLICY=ACTIVE there: the machine is not shared, and passive waits cost a wake-up at
# every barrier (dem itself chooses PASSIVE only when the user has not set the variable).
set -eu
cmd=${1:-}
case "$cmd" in
stage)
  dir=${2:-build-device}
  cmake -S . -B build-v4 -DCMAKE_BUILD_TYPE=Release -DDEM_SIMD_ARCH=v4 -DDEM_BUILD_TESTS=OFF >/dev/null
  cmake --build build-v4 --target dem-bench -j 2
  rm -rf "$dir"; mkdir -p "$dir/lib"
  cp build-v4/apps/dem-bench "$dir/"
  ldd build-v4/apps/dem-bench | awk '/=> \//{print $3} /^\t\/lib/{print $1}' | while read -r lib; do
    cp -L "$lib" "$dir/lib/"
  done
  cp "$0" "$dir/device_scaling.sh"
  cat > "$dir/run.sh" <<'RUN'
#!/bin/sh
cd "$(dirname "$0")" && exec sh ./device_scaling.sh run "$@"
RUN
  echo "staged in $dir: $(ls "$dir/lib" | tr '\n' ' ')"
  ;;
run)
  shift
  sizes=${*:-50000 200000}
  loader=$(ls lib/ld-linux-x86-64.so.* | head -n 1)
  bench() { OMP_WAIT_POLICY=ACTIVE OMP_PROC_BIND=close OMP_PLACES=cores \
            "$loader" --library-path lib ./dem-bench bench pack --cache cache --settle 0.02 --json "$@"; }
  out=${OUT:-.}/scaling.txt
  max=$(nproc)
  {
    lscpu | grep -E "Model name|^CPU\(s\)|Thread\(s\) per core|Core\(s\) per socket|Socket\(s\)|NUMA node\(s\)|L3" || true
    for n in $sizes; do
      steps=$((25000000 / n)); [ "$steps" -lt 100 ] && steps=100
      for mu in 0 0.5; do
        bench --n "$n" --friction "$mu" --steps "$steps" --repeat 3 --threads 1 --kernel scalar
        for t in 1 2 4 8 16 32; do
          [ "$t" -le "$max" ] || continue
          bench --n "$n" --friction "$mu" --steps "$steps" --repeat 3 --threads "$t"
        done
      done
    done
  } 2>&1 | tee "$out"
  ;;
*)
  echo "usage: $0 stage [DIR] | run [N...]" >&2; exit 2 ;;
esac
