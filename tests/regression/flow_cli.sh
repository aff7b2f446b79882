#!/bin/sh
# fruitcool flow end to end: output files, resuming from the state, and
# clear errors on bad input before anything big is allocated.
# usage: flow_cli.sh FRUITCOOL WORKDIR SRCDIR
set -eu
bin=$1 work=$2
rm -rf "$work" && mkdir -p "$work"
cd "$work"
fail() { echo "FAIL: $*" >&2; exit 1; }

cat > chan.ini <<'EOF'
[grid]
nx = 30
ny = 10
nz = 1
lx = 0.6
ly = 0.05
lz = 0.005
stretch_y = 2
sym_y = yes
[flow]
bc_xlo = inlet 0.05
bc_xhi = outlet
bc_ylo = wall
bc_yhi = wall
bc_zlo = symmetry
bc_zhi = symmetry
restart_every = 10
EOF

# a run cut short at 40 iterations, then resumed up to 80
"$bin" -q flow chan.ini --out run --set flow.max_iter=40 > s1.txt 2> e1.txt
for f in case.used.ini residuals.tsv flow.vtr state.fcs; do
	[ -f "run/$f" ] || fail "run/$f missing"
done
grep -q "^converged	no" s1.txt || fail "a 40-iteration run should not converge"
grep -q "did not converge" e1.txt || fail "no warning about convergence"
[ "$(wc -l < run/residuals.tsv)" -eq 41 ] || fail "residuals.tsv after 40"
head -1 run/residuals.tsv | grep -q "^iter	res_u	res_v	res_w	res_mass	dp_x	ke" \
	|| fail "residuals.tsv header"
grep -q "<VTKFile type=\"RectilinearGrid\"" run/flow.vtr || fail "vtr header"
"$bin" flow chan.ini --out run --set flow.max_iter=80 > s2.txt 2> e2.txt
grep -q "resuming from run/state.fcs at iteration 40" e2.txt || fail "no resume"
[ "$(wc -l < run/residuals.tsv)" -eq 81 ] || fail "residuals.tsv after 80"
# the same 80 iterations in one go give the same residuals
"$bin" -q flow chan.ini --out once --set flow.max_iter=80 > s3.txt 2> /dev/null
a=$(tail -1 run/residuals.tsv | cut -f1-7)
b=$(tail -1 once/residuals.tsv | cut -f1-7)
[ "$a" = "$b" ] || fail "resumed run differs: '$a' vs '$b'"
# --fresh starts over
"$bin" -q flow chan.ini --out run --fresh --set flow.max_iter=5 > /dev/null 2>&1
[ "$(wc -l < run/residuals.tsv)" -eq 6 ] || fail "--fresh did not start over"
# a converged run
"$bin" -q flow chan.ini --out conv > s4.txt 2> /dev/null
grep -q "^converged	yes" s4.txt || fail "the channel did not converge"

# bad input: each fails fast with a message naming the culprit
expect_fail() {
	msg=$1; shift
	if "$@" > out.txt 2> err.txt; then fail "should have failed: $*"; fi
	grep -q -- "$msg" err.txt || { cat err.txt >&2; fail "message lacks '$msg': $*"; }
}
expect_fail "flow.viscosity = 0 Pa s: the dynamic viscosity must be a positive" \
	"$bin" flow chan.ini --out bad --set flow.viscosity=0
expect_fail "flow.viscosity = -1 is out of range" \
	"$bin" flow chan.ini --out bad --set flow.viscosity=-1
expect_fail "grid.stretch_y = 0: the stretching ratio" \
	"$bin" flow chan.ini --out bad --set grid.stretch_y=0
expect_fail "grow by a factor" \
	"$bin" flow chan.ini --out bad --set grid.stretch_y=500
expect_fail "inconsistent boundary conditions" \
	"$bin" flow chan.ini --out bad --set flow.bc_xhi=wall
expect_fail "moves through itself" \
	"$bin" flow chan.ini --out bad --set "flow.bc_yhi=wall 0 1 0"
expect_fail "unknown boundary type 'door'" \
	"$bin" flow chan.ini --out bad --set "flow.bc_yhi=door"
start=$(date +%s)
expect_fail "GiB per rank" \
	"$bin" flow chan.ini --out bad --set grid.nx=5000 --set grid.ny=5000 --set grid.nz=5000
[ $(( $(date +%s) - start )) -lt 5 ] || fail "the memory check was slow"
echo "flow CLI: all checks passed"
