#!/bin/sh
# The immersed-wall cases under the study's treatments of the fruit
# surfaces, side by side: channel-immersed (C_f) and plate-immersed (St at
# Re_x 2e6, 3.5e6, 5e6), the wall at 0.10, 0.35, 0.60 and 0.85 of a cell,
# coarse and resolved cells, each against the grid-aligned wall on the
# same cells (signed, in %) and the spread over the positions:
#
#   no        turb.immersed_walls = no (the wall laws at the staircase
#             faces, laminar cut links: FC_VV_ATTACH=0)
#   yes/1     turb.immersed_walls = yes, ib.wall_floor = 1
#   yes/0.2   turb.immersed_walls = yes, ib.wall_floor = 0.2
#   node      the same with ib.scalar_wall = node (the heat links' wall
#             law at the cell centre's distance, not at the centroid of
#             the cut cell's fluid part; the channel has no heat)
#
# usage: sh bench/immersed_walls.sh [BUILD_DIR]      (about 2 minutes)
set -eu
build=$(cd "${1:-build}" && pwd)
bin=$build/fruitcool
[ -x "$bin" ] || { echo "immersed_walls.sh: no $bin (build first)" >&2; exit 1; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
for c in channel-immersed plate-immersed; do
	FC_VV_ATTACH=0 "$bin" validate $c > "$tmp/$c.no" 2>&1 || :
	FC_VV_WALL_FLOOR=1 "$bin" validate $c > "$tmp/$c.yes1" 2>&1 || :
	FC_VV_WALL_FLOOR=0.2 "$bin" validate $c > "$tmp/$c.yes02" 2>&1 || :
done
FC_VV_WALL_FLOOR=0.2 FC_VV_SCALAR_CENTROID=0 "$bin" validate plate-immersed \
	> "$tmp/plate-immersed.node" 2>&1 || :
: > "$tmp/channel-immersed.node"
# one row per quantity: the signed error of each treatment
table() {
	awk -F '\t' -v pat="$2" '
		FNR == 1 { t++ }
		$1 ~ /-immersed$/ && $2 ~ pat {
			if (!($2 in seen)) { seen[$2] = 1; order[++n] = $2 }
			e = $2 ~ /spread/ ? 100 * $3 : 100 * ($3 - $4) / $4
			v[$2, t] = sprintf("%+7.1f", e)
		}
		END {
			printf "%-44s %8s %8s %8s %8s\n", "quantity (%)", "no", "yes/1",
			       "yes/0.2", "node"
			for (i = 1; i <= n; i++)
				printf "%-44s %8s %8s %8s %8s\n", order[i], v[order[i], 1],
				       v[order[i], 2], v[order[i], 3],
				       (order[i], 4) in v ? v[order[i], 4] : "-"
		}' "$tmp/$1.no" "$tmp/$1.yes1" "$tmp/$1.yes02" "$tmp/$1.node"
}
echo "channel-immersed: C_f against the grid-aligned wall"
table channel-immersed '_vs_aligned$|_spread_over_positions$'
echo
echo "plate-immersed: St against the grid-aligned wall"
table plate-immersed '_vs_aligned$|_spread$'
