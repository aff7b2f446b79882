/* Benchmark: DEM packing of Braeburn apples (targets on 2 cores: the
 * 55-apple Supervent pack settled in under 10 s, the 2000-apple bin in
 * under 120 s). Prints TSV: case n threads wall_s steps sim_s
 * us_per_body_step settled templates_s.
 * usage: bench_dem [WORKDIR] [supervent55] [supervent55_lid] [bin2000]
 * (default: the two Supervent cases) */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#ifdef FC_HAVE_OPENMP
#include <omp.h>
#endif

#include "fruitcool/fruitcool.h"
#include "fruitcool/dem.h"

static int pack(const fc_shape_db *db, const char *preset, int count, int lid,
                const char *name)
{
	fc_package *pkg;
	if (fc_package_create_preset(preset, &pkg) != FC_OK)
		return 1;
	fc_dem_opts o = fc_dem_opts_default();
	o.t_max = 30;
	fc_dem *d;
	if (fc_dem_create(&o, pkg, &d) != FC_OK)
		return 1;
	double t0 = fc_time_now();
	int k0;
	if (fc_dem_add_shapes(d, (const fc_mesh *const *)db->mesh, db->n, &k0) !=
	    FC_OK)
		return 1;
	double t_tpl = fc_time_now() - t0;
	fc_fill_opts fo = {count, 1, lid};
	fc_fill_stats st;
	if (fc_dem_fill(d, &fo, &st) != FC_OK) {
		fprintf(stderr, "%s\n", fc_error_message());
		return 1;
	}
	int nt = 1;
#ifdef FC_HAVE_OPENMP
	nt = omp_get_max_threads();
#endif
	printf("%s\t%d\t%d\t%.2f\t%ld\t%.3f\t%.2f\t%d\t%.2f\n", name, count, nt,
	       st.wall_s + t_tpl, st.steps, st.t_settle,
	       1e6 * st.wall_s / ((double)st.steps * count), st.settled, t_tpl);
	fflush(stdout);
	fc_dem_destroy(&d);
	fc_package_destroy(&pkg);
	return 0;
}

int main(int argc, char **argv)
{
	const char *dir = argc > 1 ? argv[1] : "bench-dem";
	int sv = argc <= 2, svl = argc <= 2, bin = 0;
	for (int i = 2; i < argc; i++) {
		sv |= !strcmp(argv[i], "supervent55");
		svl |= !strcmp(argv[i], "supervent55_lid");
		bin |= !strcmp(argv[i], "bin2000");
	}
	fc_shape_model *m;
	if (fc_shape_model_load("braeburn", &m) != FC_OK) {
		fprintf(stderr, "%s\n", fc_error_message());
		return 1;
	}
	fc_shape_db_opts o = {120, 1, 4, 1};
	fc_shape_db *db;
	if (fc_shape_db_generate(m, &o, dir, NULL) != FC_OK ||
	    fc_shape_db_load(dir, 0, &db) != FC_OK) {
		fprintf(stderr, "%s\n", fc_error_message());
		return 1;
	}
	printf("case\tn\tthreads\twall_s\tsteps\tsim_s\tus_per_body_step\tsettled"
	       "\ttemplates_s\n");
	int rc = 0;
	if (sv)
		rc |= pack(db, "supervent", 55, 0, "supervent55");
	if (svl)
		rc |= pack(db, "supervent", 55, 1, "supervent55_lid");
	if (bin)
		rc |= pack(db, "bin", 2000, 0, "bin2000");
	fc_shape_db_destroy(&db);
	fc_shape_model_destroy(&m);
	return rc;
}
