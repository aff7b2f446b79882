#!/bin/sh
# fruitcool run end to end on a tiny study (few fruit, coarse grid): the
# outputs, the skip of current stages, the resume of a CFD run killed with
# SIGKILL, the report of the runs done when interrupted, the redo of what
# changed, and errors on bad input.
# usage: study_cli.sh FRUITCOOL WORKDIR SRCDIR
set -eu
bin=$1 work=$2 src=$(cd "$3" && pwd)
rm -rf "$work" && mkdir -p "$work"
cd "$work"
fail() { echo "FAIL: $*" >&2; exit 1; }
cp "$src/tests/regression/tiny-study.ini" tiny.ini

# 1. the whole study
"$bin" -q run tiny.ini --out run > run.txt 2> err.txt || { cat run.txt err.txt; fail "tiny study"; }
for f in case.used.ini run.log results.csv report.md report.html \
         pack/scene.fcs pack/scene-spheres.fcs shapes/shapes.csv \
         cfd/fruit-2/metrics.tsv cfd/fruit-2/surfaces.vtp cfd/fruit-2/fruit.csv \
         cfd/fruit-2/residuals.tsv cfd/spheres-2/metrics.tsv \
         figures/h-distribution-2.png figures/h-distribution-2.svg \
         figures/section-fruit-2-1.png figures/residuals-spheres-2.png \
         cfd/fruit-2/h-checks.tsv figures/h-checks-fruit-2.png; do
	[ -s "run/$f" ] || fail "run/$f missing"
done
# the final heat solves converge on these (unconverged) flows: a cycle of
# the convection limiter once held them at a residual just above heat.tol
# for all of heat.max_iter
grep "heat: not converged" err.txt && fail "a final heat solve did not converge"
head -1 run/results.csv | grep -q "^airflow_l_per_kg_s,geometry,dp_box_Pa,dp_fruit_Pa,h_avg_W_m2K" ||
	fail "results.csv lacks the Table 1 columns"
[ "$(grep -c '^2,' run/results.csv)" -eq 2 ] || fail "results.csv: two rows expected"
grep -q "^2,braeburn," run/results.csv || fail "results.csv: braeburn row"
grep -q "^2,spheres," run/results.csv || fail "results.csv: spheres row"
# physical sanity of the figures: the box costs pressure, the fruit give heat
awk -F, 'NR > 1 { if (!($3 > 0) || !($5 > 0)) exit 1 }' run/results.csv ||
	fail "results.csv: a non-positive pressure drop or h"
# the first law: the fruit cannot heat the air beyond their own temperature,
# so h_avg <= h_limit and 0 < air_effectiveness < 1 (columns by name)
awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) c[$i] = i; next }
	{ h = $c["h_avg_W_m2K"]; l = $c["h_limit_W_m2K"]; e = $c["air_effectiveness"]
	  if (!(l > 0) || !(h <= l) || !(e > 0 && e < 1) ||
	      (h / l - e) > 1e-3 * e || (e - h / l) > 1e-3 * e) exit 1
	  m = $c["h_lm_W_m2K"]; x = -l * log(1 - e)
	  if (!(m >= h) || (m - x) > 1e-3 * x || (x - m) > 1e-3 * x) exit 1 }' run/results.csv ||
	fail "results.csv: h_avg above its first-law limit, air_effectiveness not h_avg/h_limit in (0, 1), or h_lm not h_limit ln(1/(1 - e)) >= h_avg"
# the h monitor: the heat solved every flow.monitor_window (20) iterations
# of the 150, its figures in results.csv
[ "$(grep -c '^[0-9]' run/cfd/fruit-2/h-checks.tsv)" -eq 7 ] ||
	fail "h-checks.tsv: 7 checks expected in 150 iterations"
awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) c[$i] = i; next }
	{ if ($c["h_checks"] != 7 || !($c["h_change"] >= 0) ||
	      !($c["h_fruit_change"] >= 0)) exit 1 }' run/results.csv ||
	fail "results.csv: h_checks 7 and the h changes expected"
# the outlet's backflow: a number >= 0 in each row, in the metrics too
awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) c[$i] = i; next }
	{ b = $c["outlet_backflow"]; if (b !~ /^[0-9.eE+-]+$/ || !(b + 0 >= 0)) exit 1 }' \
	run/results.csv || fail "results.csv: outlet_backflow missing or not a number >= 0"
grep -q "^outlet_backflow	[0-9]" run/cfd/fruit-2/metrics.tsv ||
	fail "metrics.tsv: no outlet_backflow"
grep -q "outlet backflow" run/report.md || fail "report.md: no outlet backflow column"
grep -q "Table 1" run/report.md || fail "report.md: no Table 1"
grep -q "141.2" run/report.md || fail "report.md: the seed's values are missing"
grep -q "<table" run/report.html || fail "report.html: no table"
grep -q "data:image/png;base64" run/report.html || fail "report.html: figures not embedded"

# 2. a rerun skips every stage
"$bin" run tiny.ini --out run > run2.txt 2> err2.txt || { cat err2.txt; fail "rerun"; }
[ "$(grep -c 'current, skipped' err2.txt)" -ge 3 ] || { cat err2.txt; fail "rerun did not skip"; }
grep -q "current" run2.txt || fail "summary does not say current"
# 2b. another list of runs keeps the runs done: fruit alone is current
"$bin" run tiny.ini --out run --set study.geometries=fruit > run2b.txt 2> err2b.txt || { cat err2b.txt; fail "rerun with fruit alone"; }
grep -q "cfd/fruit-2: current, skipped" err2b.txt || { cat err2b.txt; fail "a shorter list of geometries redid the fruit run"; }
[ "$(grep -c '^2,' run/results.csv)" -eq 1 ] || fail "results.csv: one row expected for fruit alone"

# 3. a changed CFD input redoes the CFD, not the packing
cp run/pack/scene.fcs scene.before
"$bin" run tiny.ini --out run --set study.plane_gap=0.025 > run3.txt 2> err3.txt || { cat err3.txt; fail "redo"; }
grep -q "pack: current, skipped" err3.txt || { cat err3.txt; fail "packing was redone"; }
grep -q "cfd/fruit-2: current" err3.txt && fail "CFD was not redone"
cmp -s scene.before run/pack/scene.fcs || fail "scene changed"
grep -q "resuming at iteration" err3.txt && fail "a changed flow input resumed the old flow"
cut -d, -f1-4 run/results.csv > dp.before

# 3b. a changed heat setting alone solves the heat again on the stored flow
"$bin" run tiny.ini --out run --set study.plane_gap=0.025 --set heat.krylov=10 \
	> run3b.txt 2> err3b.txt || { cat err3b.txt; fail "heat redo"; }
grep -q "cfd/fruit-2: current" err3b.txt && fail "the heat was not solved again"
grep -q "cfd/fruit-2: resuming at iteration" err3b.txt || { cat err3b.txt; fail "a heat change started the flow again"; }
[ -s run/cfd/fruit-2/metrics.tsv ] || fail "heat redo left no metrics"
# the stored flow is not iterated again (converged or at max_iter): its
# pressure drops stand to the last digit
cut -d, -f1-4 run/results.csv | cmp -s - dp.before || fail "a heat change moved the flow's pressure drops"

# 4. kill -9 in the middle of a CFD run, then resume
"$bin" run tiny.ini --out kill --set flow.max_iter=400 --set flow.tol=1e-12 \
	--set flow.monitor_tol=1e-14 > /dev/null 2>&1 &
pid=$!
n=0
while [ ! -s kill/cfd/fruit-2/state.fcs ] && [ $n -lt 600 ]; do sleep 0.2; n=$((n + 1)); done
[ -s kill/cfd/fruit-2/state.fcs ] || { kill -9 $pid; fail "no state written"; }
sleep 1
kill -9 $pid 2>/dev/null || true
wait $pid 2>/dev/null || true
[ -s kill/cfd/fruit-2/metrics.tsv ] && fail "run finished before the kill"
"$bin" run tiny.ini --out kill --set flow.max_iter=400 --set flow.tol=1e-12 \
	--set flow.monitor_tol=1e-14 > kill.txt 2> killerr.txt || { cat killerr.txt; fail "resume"; }
grep -q "resuming at iteration" killerr.txt || { cat killerr.txt; fail "did not resume"; }
grep -q "pack: current, skipped" killerr.txt || fail "packing redone after the kill"
[ -s kill/cfd/fruit-2/metrics.tsv ] || fail "resumed run has no metrics"
grep -q "^iterations	400" kill/cfd/fruit-2/metrics.tsv || fail "resumed run did not reach max_iter"
# the h checks went on across the kill: every 20 iterations, each once;
# the last, on the final flow, is the final solve's h (to the checks'
# looser heat tolerance)
awk -F'\t' '/^[0-9]/ { n++; if ($1 != 20 * n) exit 1 } END { exit n != 20 }' \
	kill/cfd/fruit-2/h-checks.tsv || { cat kill/cfd/fruit-2/h-checks.tsv; fail "h-checks.tsv: not one check every 20 iterations to 400 across the kill"; }
hl=$(awk -F'\t' '/^[0-9]/ { h = $2 } END { print h }' kill/cfd/fruit-2/h-checks.tsv)
ha=$(awk '$1 == "h_avg" { print $2 }' kill/cfd/fruit-2/metrics.tsv)
awk -v a="$hl" -v b="$ha" 'BEGIN { d = a - b; if (d < 0) d = -d; exit !(d <= 1e-4 * b) }' ||
	fail "the last h check ($hl) is not the final h ($ha) on the same flow"

# 4b. SIGINT during the spheres' run: exit 130, the interrupted run keeps
# its state, and the report shows the run done (apples) without the other
rm -rf kill/cfd/spheres-2
"$bin" run tiny.ini --out kill --set flow.max_iter=400 --set flow.tol=1e-12 \
	--set flow.monitor_tol=1e-14 > int.txt 2> interr.txt &
pid=$!
n=0
while [ ! -s kill/cfd/spheres-2/state.fcs ] && [ $n -lt 600 ]; do sleep 0.2; n=$((n + 1)); done
[ -s kill/cfd/spheres-2/state.fcs ] || { kill -9 $pid; fail "no spheres state written"; }
kill -INT $pid
rc=0
wait $pid || rc=$?
[ $rc -eq 130 ] || { cat interr.txt; fail "interrupted study exited with $rc, not 130"; }
[ -s kill/cfd/spheres-2/metrics.tsv ] && fail "spheres run finished before the interrupt"
grep -q "runs done so far" interr.txt || { cat interr.txt; fail "no word of a partial report"; }
grep -q "^2,braeburn," kill/results.csv || fail "partial results.csv lacks the apples"
grep -q "^2,spheres," kill/results.csv && fail "partial results.csv has the interrupted spheres"
grep -q "braeburn" kill/report.md || fail "partial report.md lacks the apples"

# 4c. a run stopped at flow.max_iter continues from its state when the cap
# is raised (the stopping controls are not inputs of the flow's state); a
# damaged h-checks.tsv is named with its line, and the checks start again
printf '20\tbad\n' >> kill/cfd/fruit-2/h-checks.tsv
bad_line=$(wc -l < kill/cfd/fruit-2/h-checks.tsv)
"$bin" run tiny.ini --out kill --set flow.max_iter=450 --set flow.tol=1e-12 \
	--set flow.monitor_tol=1e-14 --set study.geometries=fruit > more.txt 2> moreerr.txt ||
	{ cat moreerr.txt; fail "raised max_iter"; }
grep -q "h-checks.tsv:$bad_line: expected a row of" moreerr.txt ||
	{ cat moreerr.txt; fail "a damaged h-checks.tsv was not named with its line"; }
[ "$(grep -c '^[0-9]' kill/cfd/fruit-2/h-checks.tsv)" -eq 2 ] ||
	fail "h-checks.tsv: the checks did not start again (420 and 440)"
grep -q "fruit-2: resuming at iteration 400" moreerr.txt ||
	{ cat moreerr.txt; fail "a raised flow.max_iter did not resume the stored flow"; }
grep -q "^iterations	450" kill/cfd/fruit-2/metrics.tsv || fail "the resumed run did not reach the new cap"

# 4d. the selective frequency damping, switched on for a run that did not
# settle, goes on from the run's state (it does not change the flow a
# run converges to), its filter starting at the stored velocity
"$bin" run tiny.ini --out kill --set flow.max_iter=470 --set flow.tol=1e-12 \
	--set flow.monitor_tol=1e-14 --set study.geometries=fruit \
	--set flow.sfd_gain=0.2 > sfd.txt 2> sfderr.txt ||
	{ cat sfderr.txt; fail "flow.sfd_gain on a stored run"; }
grep -q "fruit-2: resuming at iteration 450" sfderr.txt ||
	{ cat sfderr.txt; fail "switching on flow.sfd_gain did not resume the stored flow"; }
grep -q "the state has no field .*sfd_u, sfd_v, sfd_w" sfderr.txt ||
	{ cat sfderr.txt; fail "no word that the filter starts at the stored velocity"; }
grep -q "^iterations	470" kill/cfd/fruit-2/metrics.tsv || fail "the damped run did not reach its cap"

# 4e. so do the other iteration controls (the pseudo-time step, the
# relaxation of the deferred correction, relaxation factors): switched on
# for a stored run, they go on from its state; a run folder written with
# their defaults keeps its stamps
"$bin" run tiny.ini --out kill --set flow.max_iter=480 --set flow.tol=1e-12 \
	--set flow.monitor_tol=1e-14 --set study.geometries=fruit \
	--set flow.sfd_gain=0.2 --set flow.cfl=10 --set flow.dc_relax=0.5 \
	--set flow.relax_u=0.8 > cfl.txt 2> cflerr.txt ||
	{ cat cflerr.txt; fail "flow.cfl on a stored run"; }
grep -q "fruit-2: resuming at iteration 470" cflerr.txt ||
	{ cat cflerr.txt; fail "switching on flow.cfl and flow.dc_relax did not resume the stored flow"; }
grep -q "^iterations	480" kill/cfd/fruit-2/metrics.tsv || fail "the run under flow.cfl did not reach its cap"

# 5. bad input
expect_fail() {
	msg=$1; shift
	if "$@" > out.txt 2> err.txt; then fail "should have failed: $*"; fi
	grep -q -- "$msg" err.txt || { cat err.txt >&2; fail "message lacks '$msg': $*"; }
}
expect_fail "an airflow rate must be positive" "$bin" run tiny.ini --out bad --set study.rates=0
expect_fail "study.geometries: 'cubes'" "$bin" run tiny.ini --out bad --set "study.geometries=fruit cubes"
printf '[study]\nrate = 2\n' > unknown.ini
expect_fail "unknown.ini:2" "$bin" run unknown.ini --out bad
expect_fail "cannot fit" "$bin" run tiny.ini --out bad --set packing.count=500
# a heat setting is checked before the first flow, not after it
expect_fail "heat.precond = 'amg'" "$bin" run tiny.ini --out bad --set heat.precond=amg
[ ! -d bad/cfd ] || fail "heat.precond = amg: a CFD run started"
echo "study_cli: all checks passed"
