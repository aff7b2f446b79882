#!/bin/sh
# Sphere packing, fruitcool against LIGGGHTS (Debian package liggghts), on
# the same initial sphere list, material and settling criteria, over 5 seeds.
# usage: bench/dem_liggghts.sh [BUILD] [SEEDS]
# Prints TSV: code seed n wall_s steps sim_s fill_mean_m solid_fill
# us_per_particle_step, then the means and seed-to-seed deviations.
set -eu
build=${1:-build}
seeds=${2:-"1 2 3 4 5"}
tool="$build/bench/bench_dem_liggghts"
[ -x "$tool" ] || { echo "build first: $tool missing" >&2; exit 1; }
if ! command -v liggghts >/dev/null 2>&1; then
	echo "LIGGGHTS not installed (apt-get install liggghts): comparison skipped"
	exit 0
fi
np=${NP:-$(nproc)}
mpirun=""
if [ "$np" -gt 1 ] && command -v mpirun >/dev/null 2>&1; then
	mpirun="mpirun -np $np --oversubscribe"
	export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
fi
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
out="$work/results.tsv"
printf "code\tseed\tn\twall_s\tsteps\tsim_s\tfill_mean_m\tsolid_fill\tus_per_particle_step\n"
for s in $seeds; do
	dir="$work/seed$s"
	"$tool" gen "$s" "$dir"
	"$tool" run "$dir" "$s" | tee -a "$out"
	( cd "$dir"
	  t0=$(date +%s.%N)
	  $mpirun liggghts -in in.liggghts -log log.liggghts > out.txt 2>&1 ||
	    { tail -20 out.txt >&2; exit 1; }
	  t1=$(date +%s.%N)
	  awk '/^ITEM: ATOMS/{f=1;next} f && NF>=5 {print $1, $2, $3, $4, $5}' final.txt > final-spheres.txt
	  last=$(grep -E "^ *[0-9]+ +[0-9.e+-]+ +[0-9.e+-]+ +[0-9.e+-]+ +[0-9.e+-]+ *$" log.liggghts | tail -1)
	  steps=$(echo "$last" | awk '{print $1}')
	  sim=$(echo "$last" | awk '{print $2}')
	  wall=$(awk "BEGIN { print $t1 - $t0 }")
	  "$OLDPWD/$tool" analyse final-spheres.txt "$s" "$wall" "$steps" "$sim" ) | tee -a "$out"
done
awk -F'\t' '
	{ n[$1]++; for (k = 4; k <= 9; k++) { s[$1, k] += $k; q[$1, k] += $k * $k } }
	END {
		split("wall_s steps sim_s fill_mean_m solid_fill us_per_particle_step", nm, " ")
		for (c in n) for (k = 4; k <= 9; k++) {
			m = s[c, k] / n[c]; v = q[c, k] / n[c] - m * m; if (v < 0) v = 0
			printf "# %s\t%s\tmean %.5g\tsd %.3g\n", c, nm[k - 3], m, sqrt(v * n[c] / (n[c] > 1 ? n[c] - 1 : 1))
		}
	}' "$out" | sort
