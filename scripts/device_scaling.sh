#!/bin/sh
# Thread scaling beyond this machine's cores, measured on another (bare) machine.
#
#   scripts/device_scaling.sh stage [DIR]   build portable x86-64-v4 (AVX-512) and -v3 (AVX2)
#                                           dem-bench binaries here (build-v4/, build-v3/) and copy
#                                           them into DIR (default build-device) with the shared
#                                           libraries and loader they need, plus run.sh; run.sh
#                                           picks v4 where the CPU has AVX-512BW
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
  rm -rf "$dir"; mkdir -p "$dir/lib"
  for v in v4 v3; do
    arch=$v; [ "$v" = v3 ] && arch=avx2
    cmake -S . -B "build-$v" -DCMAKE_BUILD_TYPE=Release -DDEM_SIMD_ARCH=$arch -DDEM_BUILD_TESTS=OFF >/dev/null
    cmake --build "build-$v" --target dem-bench -j 2
    cp "build-$v/apps/dem-bench" "$dir/dem-bench-$v"
  done
  ldd "$dir/dem-bench-v4" | awk '/=> \//{print $3} /^\t\/lib/{print $1}' | while read -r lib; do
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
  exe=./dem-bench-v3; grep -q avx512bw /proc/cpuinfo && exe=./dem-bench-v4
  bench() { OMP_WAIT_POLICY=ACTIVE OMP_PROC_BIND=close OMP_PLACES=cores \
            "$loader" --library-path lib "$exe" bench pack --cache cache --settle 0.02 --json "$@"; }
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
