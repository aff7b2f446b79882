/* Benchmark: generating a shape database (the issue target: 120 Braeburn
 * fruit at the default resolution in under 2 s on one core).
 * Prints TSV: case n threads wall_s per_fruit_ms. */
#include <stdio.h>
#include <stdlib.h>
#ifdef FC_HAVE_OPENMP
#include <omp.h>
#endif

#include "fruitcool/fruitcool.h"

static int run(const fc_shape_model *m, int count, int threads, const char *dir)
{
#ifdef FC_HAVE_OPENMP
	omp_set_num_threads(threads);
#else
	threads = 1;
#endif
	fc_params p;
	fc_params_default(&p);
	fc_shape_db_opts o = {count, 1, (int)p.shape.resolution, 1};
	double best = 1e30;
	for (int rep = 0; rep < 3; rep++) {
		double t0 = fc_time_now();
		if (fc_shape_db_generate(m, &o, dir, NULL) != FC_OK) {
			fprintf(stderr, "%s\n", fc_error_message());
			return 1;
		}
		double t = fc_time_now() - t0;
		best = t < best ? t : best;
	}
	printf("shape_generate\t%d\t%d\t%.3f\t%.2f\n", count, threads, best,
	       1e3 * best / count);
	return 0;
}

int main(int argc, char **argv)
{
	const char *dir = argc > 1 ? argv[1] : "bench-shapes";
	fc_log_set_level(FC_LOG_WARN);
	fc_shape_model *m;
	if (fc_shape_model_load("braeburn", &m) != FC_OK) {
		fprintf(stderr, "%s\n", fc_error_message());
		return 1;
	}
	printf("case\tn\tthreads\twall_s\tper_fruit_ms\n");
	int rc = run(m, 120, 1, dir);
#ifdef FC_HAVE_OPENMP
	int nt = omp_get_num_procs();
	if (!rc && nt > 1)
		rc = run(m, 120, nt, dir);
#endif
	fc_shape_model_destroy(&m);
	return rc;
}
