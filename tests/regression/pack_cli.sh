#!/bin/sh
# fruitcool pack end to end on a tiny case, and its errors on bad input.
# usage: pack_cli.sh FRUITCOOL WORKDIR SRCDIR
set -eu
bin=$1 work=$2
rm -rf "$work" && mkdir -p "$work"
cd "$work"
fail() { echo "FAIL: $*" >&2; exit 1; }
cat > tiny.ini <<'INI'
[shape]
count = 6
seed = 2
resolution = 3

[package]
preset = open-box

[packing]
count = 8
seed = 3
INI
"$bin" -q pack tiny.ini --out run > pack.txt || { cat pack.txt; fail "tiny pack"; }
for f in case.used.ini packing.csv scene.fcs scene-spheres.fcs packed.stl packing.vtp \
         packing-summary.tsv shapes/shapes.csv; do
	[ -s "run/$f" ] || fail "run/$f missing"
done
[ "$(wc -l < run/packing.csv)" -eq 9 ] || fail "packing.csv rows"
grep -q "^porosity_box" run/packing-summary.tsv || fail "summary porosity"
grep -q "^sphere_area_vs_fruit" run/packing-summary.tsv || fail "summary spheres"
grep -q "^bodies 8" run/scene.fcs || fail "scene bodies"
grep -q "sphere" run/scene-spheres.fcs || fail "sphere scene"
grep -q "settled" pack.txt || fail "summary line"
# same seed, same packing
"$bin" -q pack tiny.ini --out run2 > /dev/null
cmp run/packing.csv run2/packing.csv || fail "same seed gave another packing"

# the seed's carton under its lid: the fruit that the lid presses settle
# (with the contacts tracked between full scans there, they kept a chatter
# of ~0.01 m/s in place and never did, packing.lid_rescan)
cat > lid.ini <<'INI'
[shape]
model = braeburn
count = 20
seed = 1
resolution = 3

[package]
preset = supervent
lid = yes

[packing]
count = 55
seed = 1
INI
"$bin" -q pack lid.ini --out lid > lid.txt 2> liderr.txt || { cat lid.txt liderr.txt; fail "the packing under the lid did not settle"; }
grep -q "^settled	1" lid/packing-summary.tsv || fail "lid: summary says not settled"

expect_fail() {
	msg=$1; shift
	if "$@" > out.txt 2> err.txt; then fail "should have failed: $*"; fi
	grep -q -- "$msg" err.txt || { cat err.txt >&2; fail "message lacks '$msg': $*"; }
}
expect_fail "packing.youngs_modulus = -3e+06 is out of range" \
	"$bin" pack tiny.ini --out bad --set packing.youngs_modulus=-3e6
expect_fail "restitution 0 must lie in (0, 1]" \
	"$bin" pack tiny.ini --out bad --set packing.restitution=0
expect_fail "packing.restitution = 1.5 is out of range" \
	"$bin" pack tiny.ini --out bad --set packing.restitution=1.5
expect_fail "cannot fit" "$bin" pack tiny.ini --out bad --set packing.count=500
expect_fail "no shapes.csv there" \
	"$bin" pack tiny.ini --out bad --set packing.database=/nonexistent/db
printf '1 0.08 0.1 0.1\n' > bad-spheres.txt
expect_fail "bad-spheres.txt:1: expected 'id d x y z'" \
	"$bin" pack tiny.ini --out bad --set packing.spheres=bad-spheres.txt
printf '[packing]\ncount = 8\nsped = 3\n' > typo.ini
expect_fail "typo.ini:3: unknown key 'sped' in section \[packing\]" "$bin" pack typo.ini
# a diverging run stops with a message and keeps what was written before
cp run/packing.csv before.csv
expect_fail "fruit" "$bin" pack tiny.ini --out run --set packing.dt=0.02
cmp run/packing.csv before.csv || fail "a failed run damaged packing.csv"
echo "pack CLI: all checks passed"
