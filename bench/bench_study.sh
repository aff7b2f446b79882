#!/bin/sh
# Wall time per stage of the quick study (examples/quick.ini) and, with
# FC_BENCH_FULL=1, of the full study at the seed's resolution
# (examples/supervent-braeburn.ini; hours on 2 cores). Each study runs in a
# fresh folder, so every stage is computed; prints the stages' timings.tsv
# (stage, status, cells, iterations, wall seconds) and the total.
# Target (issue): the full study under 20 minutes per CFD run on 2 cores.
#
# usage: sh bench/bench_study.sh [BUILD_DIR]
# environment: FC_BENCH_FULL=1, FC_BENCH_KEEP=1 keeps the run folders,
# FC_BENCH_NP ranks of the full study (default 2: mpirun -np 2 with one
# thread each, the faster layout on 2 cores; the quick study runs as
# `make run` does, one process).
set -eu
build=$(cd "${1:-build}" && pwd)
here=$(cd "$(dirname "$0")" && pwd)
src=$(cd "$here/.." && pwd)
bin=$build/fruitcool
[ -x "$bin" ] || { echo "bench_study.sh: no $bin (build first)" >&2; exit 1; }
work=$(mktemp -d)
[ "${FC_BENCH_KEEP:-0}" = 1 ] || trap 'rm -rf "$work"' EXIT
cases="quick"
[ "${FC_BENCH_FULL:-0}" = 1 ] && cases="quick supervent-braeburn"
np=${FC_BENCH_NP:-2}
for c in $cases; do
	launch=""
	if [ "$c" != quick ] && [ "$np" -gt 1 ]; then
		launch="mpirun -np $np"
		export OMP_NUM_THREADS=1 OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
	fi
	t0=$(date +%s)
	$launch "$bin" -q run "$src/examples/$c.ini" --out "$work/$c" > "$work/$c.txt" 2>&1 ||
		{ tail -20 "$work/$c.txt"; echo "bench_study.sh: $c failed" >&2; exit 1; }
	t1=$(date +%s)
	echo "# study $c on $(nproc) cores: $((t1 - t0)) s in all"
	cat "$work/$c/timings.tsv"
	echo
done
[ "${FC_BENCH_KEEP:-0}" = 1 ] && echo "# kept: $work"
exit 0
