/* fruitcool pack: the DEM packing of a case. */
#include "cli/cli.h"

#include <stdio.h>

#include "fruitcool/study.h"

int cli_cmd_pack(int argc, char **argv)
{
	fc_params p;
	char out[4096];
	int rc = cli_case_args("pack", argc, argv, &p, out, sizeof out);
	if (rc != CLI_OK)
		return rc;
	if ((rc = cli_write_used_case(&p, out)) != CLI_OK)
		return rc;
	fc_pack_result r;
	fc_status s = fc_study_pack(&p, out, &r);
	if (s != FC_OK)
		return cli_fail(s);
	const fc_packing_stats *f = &r.fruit;
	printf("packing: %d fruit in %s, %s after %.2f s simulated (%ld steps of "
	       "%.3g s), %.1f s wall\n",
	       r.count, p.package.preset, r.fill.settled ? "settled" : "NOT settled",
	       r.fill.t_settle, r.fill.steps, r.fill.dt, r.fill.wall_s);
	printf("  fill height    mean %.1f mm, top %.1f mm\n", 1e3 * f->fill_mean,
	       1e3 * f->fill_top);
	printf("  porosity       box %.4f, under the surface %.4f +- %.4f, core "
	       "%.4f +- %.4f\n",
	       1 - f->solid_box, 1 - f->solid_fill, f->err_fill, 1 - f->solid_core,
	       f->err_core);
	printf("  contacts       %.2f per fruit (fruit), %.2f (walls); deepest "
	       "%.2f mm (%.2f %% of d_eq)\n",
	       f->coordination, f->wall_contacts, 1e3 * f->max_overlap,
	       100 * f->max_overlap_rel);
	printf("  spheres        porosity box %.4f; area %+.1f %% of the fruit's; "
	       "%d pair and %d wall overlaps (deepest %.2f, %.2f mm)\n",
	       1 - r.sphere_solid_box, 100 * r.area_ratio, r.spheres.pairs,
	       r.spheres.walls, 1e3 * r.spheres.max_pair, 1e3 * r.spheres.max_wall);
	printf("  written to %s: packing.csv, scene.fcs, scene-spheres.fcs, "
	       "packed.stl, packing.vtp, packing-summary.tsv\n",
	       out);
	return r.fill.settled ? CLI_OK : CLI_FAIL;
}
