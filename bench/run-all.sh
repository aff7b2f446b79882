#!/bin/sh
# Run every benchmark of bench/ against the build folder given (default
# build). Each prints TSV; compare timings only within one run.
set -eu
build=${1:-build}
here=$(cd "$(dirname "$0")" && pwd)
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
echo "# fruitcool benchmarks, $(date -u +%Y-%m-%dT%H:%MZ), $(nproc) cores"
for b in "$build"/bench/bench_*; do
	[ -x "$b" ] || continue
	echo "## $(basename "$b")"
	"$b" "$tmp/$(basename "$b")"
done
# Benchmark scripts that compare with other codes (skip when absent).
for s in "$here"/*.sh; do
	[ "$(basename "$s")" = run-all.sh ] && continue
	echo "## $(basename "$s")"
	sh "$s" "$build" || echo "($(basename "$s") failed)"
done
