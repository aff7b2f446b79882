#!/bin/sh
# Fuzz the STL reader with libFuzzer, AddressSanitizer and UBSan.
#
#   scripts/fuzz-stl.sh [SECONDS]      (default 60)
#
# Builds tests/fuzz/fuzz_stl.c against the core and geom sources with
# clang, copies the seed corpus (tests/fuzz/corpus/fuzz_stl) to a scratch
# folder so that the inputs libFuzzer adds do not land in the repository,
# and runs for a bounded time. Exits non-zero if libFuzzer finds a crash,
# a leak, undefined behaviour or a timeout; the input that did it is left
# in the output folder as crash-*, leak-* or timeout-*.
#
# Environment: CC (default clang), FUZZ_OUT (default build-fuzz),
# FUZZ_JOBS (parallel workers, default 1).
set -eu

SECS=${1:-60}
ROOT=$(cd "$(dirname "$0")/.." && pwd)
OUT=${FUZZ_OUT:-$ROOT/build-fuzz}
CC=${CC:-clang}
JOBS=${FUZZ_JOBS:-1}

mkdir -p "$OUT"
echo "fuzz-stl: building $OUT/fuzz_stl with $CC" >&2
"$CC" -std=c11 -D_POSIX_C_SOURCE=200809L -g -O1 -fno-omit-frame-pointer \
	-fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined \
	-I"$ROOT/include" -I"$ROOT/src" \
	"$ROOT"/src/core/*.c "$ROOT"/src/geom/*.c \
	"$ROOT/tests/fuzz/fuzz_stl.c" -linih -lm -o "$OUT/fuzz_stl"

rm -rf "$OUT/corpus"
mkdir -p "$OUT/corpus"
cp "$ROOT"/tests/fuzz/corpus/fuzz_stl/* "$OUT/corpus/"

# Parallel workers log to fuzz-N.log in the current folder: keep those in
# the output folder too. One worker logs here.
cd "$OUT"
par=""
if [ "$JOBS" -gt 1 ]; then
	par="-jobs=$JOBS -workers=$JOBS"
fi
echo "fuzz-stl: running for $SECS s" >&2
status=0
ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1} \
UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1} \
"$OUT/fuzz_stl" -max_total_time="$SECS" -max_len=8192 -timeout=10 \
	-rss_limit_mb=2048 -print_final_stats=1 $par \
	-artifact_prefix="$OUT/" "$OUT/corpus" || status=$?
if [ "$status" -ne 0 ]; then
	echo "fuzz-stl: libFuzzer found a problem (exit $status); see $OUT/" >&2
	exit "$status"
fi
echo "fuzz-stl: no crash in $SECS s" >&2
