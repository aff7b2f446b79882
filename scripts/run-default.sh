#!/bin/sh
# The default study of `make run`: scripts/run-default.sh FRUITCOOL CASE OUT
# Until the whole pipeline (`fruitcool run`) exists, this generates the
# built-in Braeburn shape database and prints its summary.
set -eu
bin=$1
case_file=$2
out=$3
if "$bin" help run >/dev/null 2>&1; then
	exec "$bin" run "$case_file" --out "$out"
fi
mkdir -p "$out"
"$bin" shape info braeburn
echo
exec "$bin" shape generate --model braeburn --count 120 --seed 1 --out "$out/shapes"
