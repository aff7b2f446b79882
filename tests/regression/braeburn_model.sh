#!/bin/sh
# The committed Braeburn model regenerates byte for byte from its synthetic
# training population.  usage: braeburn_model.sh FRUITCOOL WORKDIR SRCDIR
set -eu
bin=$1 work=$2 src=$3
rm -rf "$work" && mkdir -p "$work"
"$bin" -q shape train-synthetic --cultivar braeburn --count 200 --seed 2014 \
	--out "$work/braeburn.shm"
if ! cmp "$work/braeburn.shm" "$src/data/models/braeburn.shm"; then
	echo "data/models/braeburn.shm differs from its regeneration:" >&2
	diff "$work/braeburn.shm" "$src/data/models/braeburn.shm" | head -20 >&2
	exit 1
fi
echo "braeburn.shm regenerated identically"
