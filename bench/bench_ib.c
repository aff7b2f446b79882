/* Benchmark of the immersed boundaries and of the energy equation: the
 * time to classify a packed box (cells, faces, wall distance, cut links)
 * on a grid of a given cell size, and the time per outer iteration of the
 * energy equation per million cells.
 *
 * usage: bench_ib [SCENE.fcs] [CELL_M] [HEAT_ITERS] (default: 55 spheres of
 * 77.6 mm on a jittered lattice in the Supervent box, 2 mm cells, 20
 * iterations). With a scene file of fruit meshes (`fruitcool pack`), the
 * fruit are classified from their meshes. Prints TSV. */
#include "fruitcool/fruitcool.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static fc_status lattice_scene(fc_scene **out)
{
	fc_package *p;
	FC_TRY(fc_package_create_preset("supervent", &p));
	fc_scene *s;
	fc_status st = fc_scene_create(p, &s);
	fc_package_destroy(&p);
	FC_TRY(st);
	fc_vec3 lo, hi;
	fc_package_inner(s->pkg, &lo, &hi);
	double r = 0.0388;
	int id = 1;
	fc_rng rng;
	fc_rng_init(&rng, 7, 0);
	for (int k = 0; k < 4 && id <= 55; k++)
		for (int j = 0; j < 3 && id <= 55; j++)
			for (int i = 0; i < 5 && id <= 55; i++) {
				fc_scene_body b;
				memset(&b, 0, sizeof b);
				b.id = id++;
				b.kind = FC_BODY_SPHERE;
				b.radius = r * (0.9 + 0.05 * fc_rng_uniform(&rng));
				b.c = fc_v3(lo.x + r + i * 2 * r, lo.y + r + j * 2 * r,
				            lo.z + r + k * 2 * r * 0.8);
				b.q = fc_quat_identity();
				FC_TRY(fc_scene_add(s, &b));
			}
	*out = s;
	return FC_OK;
}

int main(int argc, char **argv)
{
	const char *path = argc > 1 && strcmp(argv[1], "-") ? argv[1] : NULL;
	double h = argc > 2 ? atof(argv[2]) : 0.002;
	int niter = argc > 3 ? atoi(argv[3]) : 20;
	fc_scene *sc = NULL;
	fc_status s = path ? fc_scene_read(path, &sc) : lattice_scene(&sc);
	if (s == FC_OK && path)
		s = fc_scene_load_shapes(sc);
	if (s != FC_OK) {
		fprintf(stderr, "bench_ib: %s\n", fc_error_message());
		return 1;
	}
	fc_grid_opts go;
	fc_grid_opts_default(&go);
	double up = 0.02;
	go.lo[0] = sc->pkg->lo.x - up;
	go.len[0] = sc->pkg->hi.x - sc->pkg->lo.x + 2 * up;
	go.lo[1] = sc->pkg->lo.y;
	go.len[1] = sc->pkg->hi.y - sc->pkg->lo.y;
	go.lo[2] = sc->pkg->lo.z;
	go.len[2] = sc->pkg->hi.z - sc->pkg->lo.z + 0.05; /* fruit may heap above an open box */
	for (int a = 0; a < 3; a++)
		go.n[a] = (int)lround(go.len[a] / h);
	go.nranks = 1;
	fc_grid *g;
	if (fc_grid_create(&go, &g) != FC_OK) {
		fprintf(stderr, "bench_ib: %s\n", fc_error_message());
		return 1;
	}
	fc_ib *ib;
	if (getenv("FC_BENCH_VERBOSE"))
		fc_log_set_level(FC_LOG_DEBUG);
	double t0 = fc_time_now();
	s = fc_ib_create(g, sc, NULL, &ib);
	double tc = fc_time_now() - t0;
	if (s != FC_OK) {
		fprintf(stderr, "bench_ib: %s\n", fc_error_message());
		return 1;
	}
	fc_ib_counts cn;
	fc_ib_get_counts(ib, &cn);
	printf("case\tcells\tbodies\tthreads\twall_s\n");
	printf("classify_%s_%gmm\t%zu\t%d\t1\t%.3f\n", path ? "scene" : "lattice",
	       h * 1e3, fc_grid_cells(g), sc->n, tc);
	/* the energy equation on a uniform flow through the box */
	fc_flow_opts fo;
	fc_flow_opts_default(&fo);
	fo.init[0] = 0.5;
	fc_flow *f;
	double ti = 0;
	if (niter > 0 && fc_flow_create(g, &fo, &f) == FC_OK &&
	    fc_ib_attach(ib, f) == FC_OK) {
		fc_heat_opts ho;
		fc_heat_opts_default(&ho);
		ho.vapour = 0;
		ho.max_iter = niter;
		ho.tol = 0;
		/* the plain outer iteration (the line sweeps, on the flow as
		 * it is): the figure of docs/benchmarks.md */
		ho.krylov = 0;
		ho.project = 0;
		fc_heat_result *hr;
		fc_log_set_level(FC_LOG_ERROR);
		t0 = fc_time_now();
		if (fc_heat_solve(f, ib, &ho, &hr) == FC_OK) {
			ti = fc_time_now() - t0;
			printf("energy_iteration_per_Mcell\t%zu\t%d\t1\t%.4f\n",
			       fc_grid_cells(g), sc->n,
			       ti / niter / (fc_grid_cells(g) * 1e-6));
			fc_heat_result_destroy(&hr);
		}
		/* an outer iteration of the default solver where hypre is
		 * built in: GMRES under PFMG (to its 1e-3, at most 20) */
		ho.krylov = 20;
		ho.precond = FC_SPRECOND_PFMG;
		t0 = fc_time_now();
		if (fc_grid_have_mpi() && fc_heat_solve(f, ib, &ho, &hr) == FC_OK) {
			ti = fc_time_now() - t0;
			printf("energy_iteration_pfmg_per_Mcell\t%zu\t%d\t1\t%.4f\n",
			       fc_grid_cells(g), sc->n,
			       ti / niter / (fc_grid_cells(g) * 1e-6));
			fc_heat_result_destroy(&hr);
		}
		fc_flow_destroy(&f);
	}
	fc_ib_destroy(&ib);
	fc_grid_destroy(&g);
	fc_scene_destroy(&sc);
	return 0;
}
