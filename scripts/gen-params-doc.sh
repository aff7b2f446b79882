#!/bin/sh
# Regenerate docs/params.md from the parameter table (include/fruitcool/params.def).
# usage: scripts/gen-params-doc.sh [FRUITCOOL] [OUT]
set -eu
bin=${1:-build/fruitcool}
out=${2:-docs/params.md}
{
	echo "# Case-file parameters"
	echo
	echo "Generated from \`include/fruitcool/params.def\` by \`scripts/gen-params-doc.sh\`"
	echo "(the same listing as \`fruitcool help params\`). Every key is optional;"
	echo "unknown keys are errors. Lists (type \`list\`) take one line per entry."
	echo
	"$bin" help params --markdown
} > "$out.tmp"
mv "$out.tmp" "$out"
