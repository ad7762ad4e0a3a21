#!/bin/sh
# This engine against LAMMPS on the same packing at 1 to 16 ranks, measured on another (bare)
# machine with more cores (scripts/lammps_compare.sh is the same comparison on this one).
#
#   scripts/device_lammps.sh stage [DIR] [N] [SETTLE] [here|there]
#       stages device_ranks.sh's portable dem-bench and OpenMPI runtime into DIR (default
#       build-device-lammps), then Debian's lmp with its libraries, the settled packings of N
#       grains (default 50000, settled SETTLE = 0.35 s: dem's cache and the LAMMPS data files,
#       made here by lammps_compare.sh when missing) and run.sh. `there` stages no packings:
#       the other machine settles them on all its cores at its first run.sh (a large bed's
#       files are larger than what travels; the settle's bits do not depend on the threads)
#   DIR/run.sh [R...]
#       on the other machine, for friction 0 and 0.5 and each R (default 1 2 4 8 16): dem on R
#       processes of one thread, dem on one process of R threads, and LAMMPS on R ranks, the
#       three alternating ROUNDS (default 2) times, each timing STEPS steps (default 1000);
#       prints the best of each and the ratios, and writes them to ${OUT:-.}/lammps.txt
#   DIR/run.sh settle
#       only settles the packings missing from DIR/cache (as the first run.sh would)
#
# Each process is bound to a core of its own, threads one to a core (as device_ranks.sh does).
set -eu
cmd=${1:-}
case "$cmd" in
stage)
  dir=${2:-build-device-lammps}; n=${3:-50000}; settle=${4:-0.35}; where=${5:-here}
  case "$where" in here|there) ;; *) echo "device_lammps: where the packings settle: here or there, got '$where'" >&2; exit 2 ;; esac
  command -v lmp >/dev/null 2>&1 || { echo "device_lammps: 'lmp' not found (apt-get install -y lammps)" >&2; exit 1; }
  cache=out/bench-cache
  [ "$where" = there ] || for mu in 0 0.5; do
    if [ ! -f "$cache/pack_n${n}_mu${mu}_t${settle}.data" ] || [ ! -f "$cache/pack_n${n}_mu${mu}_t${settle}.ckpt" ]; then
      ROUNDS=1 CACHE=$cache sh scripts/lammps_compare.sh "$n" "$settle" 100
      break
    fi
  done
  sh scripts/device_ranks.sh stage "$dir"
  cp /usr/bin/lmp "$dir/lmp.bin"
  ldd /usr/bin/lmp | awk '/=> \//{print $3}' | while read -r lib; do
    [ -e "$dir/lib/$(basename "$lib")" ] || cp -L "$lib" "$dir/lib/"
  done
  mkdir -p "$dir/cache"
  [ "$where" = there ] || for mu in 0 0.5; do
    cp "$cache/pack_n${n}_mu${mu}_t${settle}.ckpt" "$cache/pack_n${n}_mu${mu}_t${settle}.data" "$dir/cache/"
  done
  cp scripts/lammps_compare.sh "$dir/"
  cp "$0" "$dir/device_lammps.sh"
  cat > "$dir/run.sh" <<RUN
#!/bin/sh
cd "\$(dirname "\$0")" && exec sh ./device_ranks.sh exec sh ./device_lammps.sh timed $n $settle "\$@"
RUN
  du -sh "$dir"
  ;;
timed)
  # Inside device_ranks.sh exec: OpenMPI's environment is set and $DEM_LOADER names the loader.
  shift
  n=$1; settle=$2; shift 2
  ranks=${*:-1 2 4 8 16}
  rounds=${ROUNDS:-2}
  steps=${STEPS:-1000}
  here=$(pwd)
  # The packings missing from the cache, settled here by one process on every core, with
  # the LAMMPS data files written from the same state. OMP_WAIT_POLICY is set: unset, dem
  # re-executes itself to set it (/proc/self/exe, here the staged loader, not dem-bench).
  for mu in 0 0.5; do
    base="$here/cache/pack_n${n}_mu${mu}_t${settle}"
    [ -f "$base.ckpt" ] && [ -f "$base.data" ] && continue
    rm -f "$base.ckpt" "$base.data"
    echo "device_lammps: settling $n grains, friction $mu, for $settle s on $(nproc) threads" >&2
    s0=$(date +%s)
    OMP_WAIT_POLICY=ACTIVE OMP_PROC_BIND=close OMP_PLACES=cores "$DEM_LOADER" --library-path "$here/lib:$LD_LIBRARY_PATH" ./dem-bench bench \
      pack --n "$n" --settle "$settle" --friction "$mu" --steps 10 --repeat 1 --threads "$(nproc)" \
      --cache "$here/cache" --lammps-data "$base.data" --json > /dev/null || exit 1
    echo "device_lammps: settled in $(( $(date +%s) - s0 )) s" >&2
  done
  [ "$ranks" = settle ] && exit 0
  out=${OUT:-.}/lammps.txt
  work=$(mktemp -d)
  trap 'rm -rf "$work"' EXIT
  # Each figure is checked where it is made: a failed run ends the table with its error and a
  # non-zero status (dash has no pipefail; a failure inside $(...) would leave a 0 behind).
  run_dem() {  # processes threads mu: prints particle-steps/s
    OMP_WAIT_POLICY=ACTIVE OMP_PROC_BIND=close OMP_PLACES=cores \
      mpirun -np "$1" --map-by "slot:PE=$2" --bind-to core -x OMP_WAIT_POLICY -x OMP_PROC_BIND -x OMP_PLACES \
      -x LD_LIBRARY_PATH "$DEM_LOADER" --library-path "$here/lib:$LD_LIBRARY_PATH" ./dem-bench bench pack --n "$n" \
      --settle "$settle" --friction "$3" --steps "$steps" --repeat 3 --threads "$2" --cache "$here/cache" --json \
      > "$work/dem.json" 2> "$work/dem.err" || { cat "$work/dem.err" >&2; return 1; }
    sed -n 's/.*"particle_steps_per_s": \([0-9.e+]*\).*/\1/p' "$work/dem.json"
  }
  run_lammps() {  # ranks: prints particle-steps/s
    (cd "$work" && mpirun -np "$1" --map-by slot:PE=1 --bind-to core -x LD_LIBRARY_PATH \
      "$DEM_LOADER" --library-path "$here/lib:$LD_LIBRARY_PATH" "$here/lmp.bin" -in in.pack -log log.lammps -screen none) ||
      { tail -20 "$work/log.lammps" >&2; return 1; }
    grep "^Loop time" "$work/log.lammps" | tail -1 | awk -v s="$steps" '{ printf "%.4g\n", $(NF-1) * s / $4 }'
  }
  figure() {  # command...: the figure it printed; fails where it failed or printed none
    f=$("$@") || { echo "device_lammps: $* failed" >&2; return 1; }
    [ -n "$f" ] || { echo "device_lammps: $* printed no figure" >&2; return 1; }
    echo "$f"
  }
  best() { awk -v a="$1" -v b="$2" 'BEGIN { print (b > a ? b : a) }'; }
  # The table; run where a failure is tested (so set -e is off in it), each step checked.
  table() {
    lscpu | grep -E "Model name|^CPU\(s\)|Thread\(s\) per core|Core\(s\) per socket|Socket\(s\)|NUMA node\(s\)|L3" || true
    for mu in 0 0.5; do
      sh ./lammps_compare.sh input "$mu" "$here/cache/pack_n${n}_mu${mu}_t${settle}.data" "$steps" > "$work/in.pack" ||
        return 1
      for r in $ranks; do
        procs=0; threads=0; lammps=0; k=0
        while [ "$k" -lt "$rounds" ]; do
          k=$((k + 1))
          v=$(figure run_dem "$r" 1 "$mu") || return 1
          procs=$(best "$procs" "$v")
          v=$(figure run_dem 1 "$r" "$mu") || return 1
          threads=$(best "$threads" "$v")
          v=$(figure run_lammps "$r") || return 1
          lammps=$(best "$lammps" "$v")
        done
        awk -v mu="$mu" -v r="$r" -v n="$n" -v p="$procs" -v t="$threads" -v l="$lammps" -v k="$rounds" 'BEGIN {
          printf "friction %s, %d grains, %d cores: dem %d processes %.4g, dem %d threads %.4g, LAMMPS %d ranks %.4g particle-steps/s (best of %d); ratios %.2f, %.2f\n",
            mu, n, r, r, p, r, t, r, l, k, p / l, t / l }'
      done
    done
  }
  status=0
  table > "$out" 2>&1 || status=$?
  cat "$out"
  exit "$status"
  ;;
*)
  echo "usage: $0 stage [DIR] [N] [SETTLE] [here|there] | DIR/run.sh [R...|settle]" >&2; exit 2 ;;
esac
