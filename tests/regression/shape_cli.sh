#!/bin/sh
# The shape commands end to end, and their errors on bad input.
# usage: shape_cli.sh FRUITCOOL WORKDIR SRCDIR
set -eu
bin=$1 work=$2
rm -rf "$work" && mkdir -p "$work"
cd "$work"
fail() { echo "FAIL: $*" >&2; exit 1; }

# generate: files, table, reproducibility
"$bin" -q shape generate --model braeburn --count 6 --seed 3 --out db > gen.txt
[ -f db/0006.stl ] || fail "0006.stl missing"
[ -f db/model.shm ] || fail "model.shm missing"
head -1 db/shapes.csv | grep -q '^id,stl,volume_m3,area_m2,deq_m,height_m,width_m,mass_kg,area_per_volume_1_m' \
	|| fail "shapes.csv header"
[ "$(wc -l < db/shapes.csv)" -eq 7 ] || fail "shapes.csv rows"
grep -q "volume \[cm3\]" gen.txt || fail "summary"
"$bin" -q shape generate --model db/model.shm --count 6 --seed 3 --out db2 > /dev/null
cmp db/0004.stl db2/0004.stl || fail "same seed gave different bytes"

# info on a name and on a file
"$bin" shape info braeburn | grep -q "synthetic       yes" || fail "info braeburn"
"$bin" shape info db/model.shm | grep -q "degree          12" || fail "info file"

# fit a model to scans (the generated meshes)
"$bin" -q shape fit --out fitted.shm --degree 8 --cultivar test db/*.stl > fit.txt
grep -q "model fitted.shm: 6 scans, degree 8" fit.txt || fail "fit summary"
"$bin" shape info fitted.shm | grep -q "cultivar        test" || fail "fitted info"

# errors: each must fail cleanly with a message naming the culprit
expect_fail() {
	msg=$1; shift
	if "$@" > out.txt 2> err.txt; then fail "should have failed: $*"; fi
	grep -q -- "$msg" err.txt || { cat err.txt >&2; fail "message lacks '$msg': $*"; }
}
expect_fail "no built-in shape model 'pear'" "$bin" shape generate --model pear --count 2 --out x
expect_fail "--out DIR is required" "$bin" shape generate --model braeburn
expect_fail "--count: 'zero' is not an integer" "$bin" shape generate --count zero --out x
printf 'solid broken\n  facet normal 0 0 1\n    outer loop\n      vertex 0 0 nan\n' > bad.stl
expect_fail "bad.stl" "$bin" shape fit --out m.shm bad.stl db/0001.stl
head -c 100 db/0001.stl > trunc.stl
expect_fail "trunc.stl" "$bin" shape fit --out m.shm trunc.stl db/0001.stl
[ ! -f m.shm ] || fail "a failed fit left a model file"
printf 'fruitcool-shape-model 1\ncultivar x\n' > short.shm
expect_fail "short.shm:" "$bin" shape info short.shm
expect_fail "give at least two scans" "$bin" shape fit --out m.shm db/0001.stl
echo "shape CLI: all checks passed"
