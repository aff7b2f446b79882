#!/bin/sh
# docs/params.md is current with the parameter table.
# usage: params_doc.sh FRUITCOOL WORKDIR SRCDIR
set -eu
bin=$1 work=$2 src=$3
mkdir -p "$work"
sh "$src/scripts/gen-params-doc.sh" "$bin" "$work/params.md"
if ! cmp -s "$work/params.md" "$src/docs/params.md"; then
	echo "docs/params.md is out of date: run scripts/gen-params-doc.sh" >&2
	diff "$src/docs/params.md" "$work/params.md" | head -20 >&2
	exit 1
fi
echo "docs/params.md is current"
