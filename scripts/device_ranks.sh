#!/bin/sh
# Rank (MPI) scaling beyond this machine's cores, measured on another (bare) machine.
#
#   scripts/device_ranks.sh stage [DIR]   build a portable x86-64-v4 (AVX-512) dem-bench with MPI
#                                         (build-v4-mpi/) and copy it into DIR (default
#                                         build-device-mpi) with the shared libraries and loader
#                                         it needs, Debian's OpenMPI runtime (mpirun, its
#                                         components and help texts, and their libraries) and
#                                         run.sh
#   DIR/run.sh N [R:T...]                 on the other machine: the bench pack of N grains,
#                                         frictionless and friction 0.5, on R ranks of T threads
#                                         each (default 1:1 1:16 2:8 4:4 8:2 16:1); prints JSON
#                                         lines and writes them to ${OUT:-.}/ranks.txt; FRICTION
#                                         picks the friction coefficients (default "0 0.5")
#   DIR/device_ranks.sh exec COMMAND...   runs COMMAND in DIR with the staged OpenMPI's
#                                         environment (scripts/device_lammps.sh's runs)
#
# The OpenMPI runtime is relocated with OPAL_PREFIX (Debian builds it prefix-relative), and
# only its shared-memory transport is used (self, vader): one machine, no network. Each rank
# is bound to T cores of its own (--map-by slot:PE=T), its OpenMP threads one to a core there.
set -eu
cmd=${1:-}

# The staged OpenMPI runtime's environment, in a staged folder (the current one); DEM_LOADER
# names the staged loader that runs the staged programs on their own libraries.
mpi_env() {
  here=$(pwd)
  export OPAL_PREFIX="$here/ompi/usr" PMIX_INSTALL_PREFIX="$here/ompi/usr"
  export PATH="$here/ompi/usr/bin:$PATH"
  export LD_LIBRARY_PATH="$here/ompi/usr/lib/x86_64-linux-gnu:$here/ompi/usr/lib/x86_64-linux-gnu/openmpi/lib:$here/ompi/lib"
  export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_btl=self,vader OMPI_MCA_pml=ob1
  export OMPI_MCA_mca_base_component_show_load_errors=0 OMPI_MCA_btl_vader_single_copy_mechanism=none
  export PMIX_MCA_pcompress_base_silence_warning=1
  DEM_LOADER="$here/$(ls lib/ld-linux-x86-64.so.* 2>/dev/null | head -n 1)"
  [ -f "$DEM_LOADER" ] || { echo "device_ranks: no staged loader in $here/lib (run the stage step)" >&2; exit 1; }
  export DEM_LOADER
}
case "$cmd" in
stage)
  dir=${2:-build-device-mpi}
  rm -rf "$dir"; mkdir -p "$dir/lib" "$dir/ompi"
  cmake -S . -B build-v4-mpi -DCMAKE_BUILD_TYPE=Release -DDEM_SIMD_ARCH=v4 -DDEM_BUILD_TESTS=OFF -DDEM_MPI=on >/dev/null
  cmake --build build-v4-mpi --target dem-bench -j 2
  cp build-v4-mpi/apps/dem-bench "$dir/dem-bench"
  ldd "$dir/dem-bench" | awk '/=> \//{print $3} /^\t\/lib/{print $1}' | while read -r lib; do cp -L "$lib" "$dir/lib/"; done
  # mpirun and what it loads, under ompi/ as under / (docs and manual pages left out).
  for pkg in openmpi-bin libopenmpi3 openmpi-common libpmix2; do dpkg -L "$pkg"; done | sort -u | while read -r f; do
    case "$f" in /usr/share/doc/*|/usr/share/man/*) continue ;; esac
    if [ -f "$f" ] || [ -L "$f" ]; then mkdir -p "$dir/ompi$(dirname "$f")"; cp -P "$f" "$dir/ompi$f"; fi
  done
  mkdir -p "$dir/ompi/lib"
  find "$dir/ompi" -type f \( -name '*.so*' -o -path '*/bin/*' \) | while read -r f; do
    ldd "$f" 2>/dev/null | awk '/=> \//{print $3}'
  done | sort -u | while read -r lib; do
    base=$(basename "$lib")
    # The C library stays the other machine's own: mpirun and the shell tools run on it.
    case "$base" in libc.so*|libm.so*|libpthread.so*|libdl.so*|librt.so*|ld-linux*) continue ;; esac
    [ -e "$dir/ompi/usr/lib/x86_64-linux-gnu/$base" ] || cp -L "$lib" "$dir/ompi/lib/"
  done
  cp "$0" "$dir/device_ranks.sh"
  cat > "$dir/run.sh" <<'RUN'
#!/bin/sh
cd "$(dirname "$0")" && exec sh ./device_ranks.sh run "$@"
RUN
  du -sh "$dir"
  ;;
run)
  shift
  n=${1:-1000000}; [ $# -gt 0 ] && shift
  layouts=${*:-1:1 1:16 2:8 4:4 8:2 16:1}
  mpi_env
  here=$(pwd); loader=$DEM_LOADER
  out=${OUT:-.}/ranks.txt
  steps=$((25000000 / n)); [ "$steps" -lt 20 ] && steps=20
  {
    lscpu | grep -E "Model name|^CPU\(s\)|Thread\(s\) per core|Core\(s\) per socket|Socket\(s\)|NUMA node\(s\)|L3" || true
    for mu in ${FRICTION:-0 0.5}; do
      for l in $layouts; do
        r=${l%%:*}; t=${l##*:}
        echo "# $n grains, friction $mu, $r ranks x $t threads"
        OMP_WAIT_POLICY=ACTIVE OMP_PROC_BIND=close OMP_PLACES=cores \
          mpirun -np "$r" --map-by "slot:PE=$t" --bind-to core -x OMP_WAIT_POLICY -x OMP_PROC_BIND -x OMP_PLACES \
          -x LD_LIBRARY_PATH \
          "$loader" --library-path "$here/lib:$LD_LIBRARY_PATH" ./dem-bench bench pack --n "$n" --friction "$mu" --settle 0.01 --steps "$steps" \
          --repeat 3 --threads "$t" --json
      done
    done
  } 2>&1 | tee "$out"
  ;;
exec)
  # A command in the staged folder with OpenMPI's environment set (scripts/device_lammps.sh).
  shift
  [ $# -gt 0 ] || { echo "usage: $0 exec COMMAND..." >&2; exit 2; }
  cd "$(dirname "$0")"
  mpi_env
  exec "$@"
  ;;
*)
  echo "usage: $0 stage [DIR] | run N [R:T...] | exec COMMAND..." >&2; exit 2 ;;
esac
