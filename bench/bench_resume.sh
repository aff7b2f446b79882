#!/bin/sh
# Seconds per flow iteration of a stored CFD run, settled: each binary
# given resumes the same stored state (a study's run folder) for N more
# iterations in a copy of the study, one binary after the other, and the
# script prints the mean time per iteration of each and whether their
# residual histories agree bit for bit (a change meant to be exact, such
# as a faster loop, must print "identical").
#
# usage: sh bench/bench_resume.sh STUDY_DIR RUN CASE.ini N BINARY...
#   STUDY_DIR  a study's output folder (shapes/, pack/, cfd/RUN/state.fcs)
#   RUN        the run folder under cfd/, e.g. fruit-3
#   CASE.ini   the case the study ran (its rate and geometry are taken
#              from RUN)
#   N          iterations to add to the stored ones
# environment: FC_BENCH_NP ranks (default 2, mpirun when above 1).
#
# The stored run must have the current form of its stamps (.inputs and
# .stop); one written by an older binary is brought to it by any run of
# the same case with other heat settings. The heat solve after the added
# iterations is cut to one iteration (heat.max_iter = 1): it fails, which
# the script expects; only the flow's time is measured.
set -eu
[ $# -ge 5 ] || { sed -n '2,21p' "$0" >&2; exit 2; }
study=$1 run=$2 case=$3 n=$4
shift 4
np=${FC_BENCH_NP:-2}
state=$study/cfd/$run
[ -f "$state/state.fcs" ] && [ -f "$state/.stop" ] ||
	{ echo "bench_resume.sh: no state.fcs and .stop in $state" >&2; exit 1; }
geom=${run%-*}
rate=${run##*-}
done_it=$(tail -n 1 "$state/residuals.tsv" | cut -f1)
total=$((done_it + n))
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
export OMP_NUM_THREADS=1 OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
q=0
for bin in "$@"; do
	q=$((q + 1))
	d=$work/s$q
	mkdir -p "$d/cfd/$run"
	cp -r "$study/shapes" "$study/pack" "$d/"
	cp "$state/state.fcs" "$state/.inputs" "$state/.stop" \
	   "$state/residuals.tsv" "$d/cfd/$run/"
	launch=""
	[ "$np" -gt 1 ] && launch="mpirun -np $np"
	$launch "$bin" run "$case" --out "$d" --set study.rates="$rate" \
		--set study.geometries="$geom" --set flow.max_iter="$total" \
		--set heat.max_iter=1 > "$d/out.txt" 2>&1 || true
	grep -q "resuming at iteration $done_it" "$d/run.log" ||
		{ tail -5 "$d/run.log"; echo "bench_resume.sh: $bin did not resume" >&2; exit 1; }
	# wall_s restarts at the resume: the mean over the added iterations
	# after the first (which carries the set-up)
	awk -F '\t' -v a="$done_it" -v bin="$bin" '
		$1 == a + 1 { t0 = $NF }
		$1 > a + 1 { t1 = $NF; m = $1 - a - 1 }
		END { printf "%s\t%d iterations\t%.4f s per iteration\n", bin, m, (t1 - t0) / m }
	' "$d/cfd/$run/residuals.tsv"
	awk -F '\t' -v a="$done_it" '$1 > a { NF = NF - 1; print }' OFS='\t' \
		"$d/cfd/$run/residuals.tsv" > "$d/hist.tsv"
done
q=1
for bin in "$@"; do
	if [ $q -gt 1 ]; then
		if cmp -s "$work/s1/hist.tsv" "$work/s$q/hist.tsv"; then
			echo "binary $q: residual history identical to binary 1"
		else
			echo "binary $q: residual history differs from binary 1"
		fi
	fi
	q=$((q + 1))
done
