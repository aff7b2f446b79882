/* Benchmark of the CFD kernels: the achieved memory bandwidth of the
 * momentum assembly, the line smoother and the pressure assembly and
 * correction (bytes from the traffic model of fc_flow_stats over measured
 * time) against STREAM-like copy and triad kernels on the same machine,
 * the time per cell and iteration, and the memory per cell.
 *
 * usage: bench_flow [TMPDIR] [N] [ITERATIONS] [auto|hypre-pcg|mg] (default
 * 100^3 cells, 10 iterations of the 3D lid-driven cavity at Re 100, the
 * default pressure solver). Prints TSV. */
#include "fruitcool/fruitcool.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#ifdef FC_HAVE_OPENMP
#include <omp.h>
#endif

/* STREAM-like kernels (McCalpin): best of 5 over arrays far larger than
 * the caches; bytes counted as STREAM does (no write-allocate traffic). */
static void stream(double *copy_gbs, double *triad_gbs)
{
	const long n = 20L * 1000 * 1000;
	double *a = malloc((size_t)n * sizeof *a), *b = malloc((size_t)n * sizeof *b),
	       *c = malloc((size_t)n * sizeof *c);
	if (!a || !b || !c) {
		*copy_gbs = *triad_gbs = 0;
		free(a);
		free(b);
		free(c);
		return;
	}
#pragma omp parallel for schedule(static)
	for (long i = 0; i < n; i++) {
		a[i] = 1.0;
		b[i] = 2.0;
		c[i] = 0.0;
	}
	double best_c = 1e30, best_t = 1e30;
	for (int r = 0; r < 5; r++) {
		double t0 = fc_time_now();
#pragma omp parallel for schedule(static)
		for (long i = 0; i < n; i++)
			c[i] = a[i];
		double t1 = fc_time_now();
#pragma omp parallel for schedule(static)
		for (long i = 0; i < n; i++)
			a[i] = b[i] + 3.0 * c[i];
		double t2 = fc_time_now();
		if (t1 - t0 < best_c)
			best_c = t1 - t0;
		if (t2 - t1 < best_t)
			best_t = t2 - t1;
	}
	*copy_gbs = 16.0 * n / best_c / 1e9;
	*triad_gbs = 24.0 * n / best_t / 1e9;
	if (a[n / 2] < 0) /* keep the loops */
		printf("#\n");
	free(a);
	free(b);
	free(c);
}

/* Peak resident memory of this process [bytes]. */
static double peak_rss(void)
{
	FILE *fp = fopen("/proc/self/status", "r");
	if (!fp)
		return 0;
	char line[256];
	double kb = 0;
	while (fgets(line, sizeof line, fp))
		if (sscanf(line, "VmHWM: %lf kB", &kb) == 1)
			break;
	fclose(fp);
	return kb * 1024;
}

int main(int argc, char **argv)
{
	int n = argc > 2 ? atoi(argv[2]) : 100;
	int iters = argc > 3 ? atoi(argv[3]) : 10;
	if (n < 8 || iters < 1) {
		fprintf(stderr, "usage: bench_flow [TMPDIR] [N >= 8] [ITERATIONS]\n");
		return 2;
	}
	int threads = 1;
#ifdef FC_HAVE_OPENMP
	threads = omp_get_max_threads();
#endif
	double copy_gbs, triad_gbs;
	fc_grid_opts go;
	fc_grid_opts_default(&go);
	go.n[0] = go.n[1] = go.n[2] = n;
	fc_flow_opts fo;
	fc_flow_opts_default(&fo);
	fo.rho = 1;
	fo.mu = 0.01;
	for (int a = 0; a < 3; a++)
		for (int s = 0; s < 2; s++) {
			fo.bc[a][s].type = FC_BC_WALL;
			memset(fo.bc[a][s].vel, 0, sizeof fo.bc[a][s].vel);
		}
	fo.bc[2][1].vel[0] = 1;
	fo.max_iter = iters;
	fo.tol = 0;
	if (argc > 4 && !strcmp(argv[4], "mg"))
		fo.psolver = FC_PSOLVER_MG;
	else if (argc > 4 && !strcmp(argv[4], "hypre-pcg"))
		fo.psolver = FC_PSOLVER_HYPRE_PCG;
	fc_grid *g = NULL;
	fc_flow *f = NULL;
	fc_status s = fc_grid_create(&go, &g);
	double rss1 = peak_rss(); /* MPI, hypre and the grid */
	if (s == FC_OK)
		s = fc_flow_create(g, &fo, &f);
	fc_flow_stats st;
	memset(&st, 0, sizeof st);
	if (s == FC_OK)
		s = fc_flow_solve(f, &st);
	if (s != FC_OK) {
		fprintf(stderr, "bench_flow: %s\n", fc_error_message());
		fc_flow_destroy(&f);
		fc_grid_destroy(&g);
		fc_grid_mpi_finalize();
		return 1;
	}
	double cells = fc_grid_global_cells(g);
	double rss = peak_rss();
	stream(&copy_gbs, &triad_gbs); /* after: VmHWM is a high-water mark */
	if (g->rank == 0) {
		printf("case\tcells\tthreads\tranks\titerations\twall_s\tus_per_cell_iter\n");
		printf("cavity3d\t%.0f\t%d\t%d\t%d\t%.3f\t%.4f\n", cells, threads,
		       g->nranks, st.iterations, st.wall_s, st.us_per_cell_iter);
		printf("\nkernel\tseconds\tGB_per_s\tfraction_of_stream_triad\n");
		double k[3][2] = {{st.t_massemble, st.bytes_massemble},
		                  {st.t_msolve, st.bytes_msolve},
		                  {st.t_passemble, st.bytes_passemble}};
		const char *names[3] = {"momentum_assembly", "momentum_line_gs",
		                        "pressure_assembly_correction"};
		for (int q = 0; q < 3; q++) {
			double gbs = k[q][1] / k[q][0] / 1e9;
			printf("%s\t%.3f\t%.2f\t%.2f\n", names[q], k[q][0], gbs,
			       gbs / triad_gbs);
		}
		printf("pressure_solve\t%.3f\t-\t-\n", st.t_psolve);
		printf("stream_copy\t-\t%.2f\t%.2f\n", copy_gbs, copy_gbs / triad_gbs);
		printf("stream_triad\t-\t%.2f\t1.00\n", triad_gbs);
		printf("\nmemory\tbytes_per_cell\n");
		printf("peak_rss_of_the_solver\t%.0f\n", (rss - rss1) / cells);
		printf("model_estimate\t%.0f\n",
		       fc_flow_memory_estimate(&go, &fo, g->nranks) / (cells / g->nranks));
		printf("process_before_the_solver\t%.0f\n", rss1 / cells);
	}
	fc_flow_destroy(&f);
	fc_grid_destroy(&g);
	fc_grid_mpi_finalize();
	return 0;
}
