/* grid: options and their checks, node coordinates and stretching, ghost
 * geometry, indexing, halo and reductions on one rank, VTK and state files. */
#include "fc_test.h"

#include <string.h>

static fc_grid *make(int nx, int ny, int nz)
{
	fc_grid_opts o;
	fc_grid_opts_default(&o);
	o.n[0] = nx;
	o.n[1] = ny;
	o.n[2] = nz;
	fc_grid *g = NULL;
	FC_ASSERT_OK(fc_grid_create(&o, &g));
	return g;
}

static void test_checks(void **state)
{
	(void)state;
	fc_grid_opts o;
	fc_grid_opts_default(&o);
	FC_ASSERT_OK(fc_grid_check(&o));
	o.n[1] = 0;
	FC_ASSERT_FAILS(fc_grid_check(&o), FC_ERR_ARG, "grid.ny = 0");
	fc_grid_opts_default(&o);
	o.len[2] = -1;
	FC_ASSERT_FAILS(fc_grid_check(&o), FC_ERR_ARG, "grid.lz = -1");
	fc_grid_opts_default(&o);
	o.stretch[0] = 0;
	FC_ASSERT_FAILS(fc_grid_check(&o), FC_ERR_ARG,
	                "grid.stretch_x = 0: the stretching ratio");
	o.stretch[0] = NAN;
	FC_ASSERT_FAILS(fc_grid_check(&o), FC_ERR_ARG, "grid.stretch_x = nan");
	o.stretch[0] = 1000; /* 16 cells: growth 1.58 per cell */
	FC_ASSERT_FAILS(fc_grid_check(&o), FC_ERR_ARG, "grow by a factor");
	fc_grid_opts_default(&o);
	double bad[17];
	for (int i = 0; i <= 16; i++)
		bad[i] = i;
	bad[5] = 3;
	o.nodes[0] = bad;
	FC_ASSERT_FAILS(fc_grid_check(&o), FC_ERR_ARG, "node 5 along x");
	/* nothing was allocated: a huge grid passes the grid check (its
	 * memory is the flow's business) without touching memory */
	fc_grid_opts_default(&o);
	o.n[0] = o.n[1] = o.n[2] = 1 << 20;
	FC_ASSERT_OK(fc_grid_check(&o));
}

static void test_nodes(void **state)
{
	(void)state;
	fc_grid_opts o;
	fc_grid_opts_default(&o);
	o.n[0] = 20;
	o.len[0] = 2.0;
	o.lo[0] = -1;
	o.stretch[0] = 4;
	o.n[1] = 21;
	o.stretch[1] = 3;
	o.symmetric[1] = 1;
	o.n[2] = 4;
	fc_grid *g;
	FC_ASSERT_OK(fc_grid_create(&o, &g));
	assert_int_equal(g->nranks, 1);
	FC_ASSERT_CLOSE(g->x[0][0], -1, 0, 1e-15);
	FC_ASSERT_CLOSE(g->x[0][20], 1, 0, 1e-15);
	FC_ASSERT_CLOSE(g->dx[0][19] / g->dx[0][0], 4, 1e-12, 0);
	double q = g->dx[0][1] / g->dx[0][0];
	for (int i = 1; i < 20; i++)
		FC_ASSERT_CLOSE(g->dx[0][i] / g->dx[0][i - 1], q, 1e-12, 0);
	/* symmetric: middle over end, mirror image */
	FC_ASSERT_CLOSE(g->dx[1][10] / g->dx[1][0], 3, 1e-12, 0);
	for (int j = 0; j < 21; j++)
		FC_ASSERT_CLOSE(g->dx[1][j], g->dx[1][20 - j], 1e-12, 0);
	/* ghosts mirror the boundary cells; centres and distances agree */
	for (int a = 0; a < 3; a++) {
		int n = g->n[a];
		FC_ASSERT_CLOSE(g->dx[a][-1], g->dx[a][0], 1e-12, 0);
		FC_ASSERT_CLOSE(g->dx[a][-2], g->dx[a][1 < n ? 1 : 0], 1e-12, 0);
		FC_ASSERT_CLOSE(g->dx[a][n], g->dx[a][n - 1], 1e-12, 0);
		for (int i = -FC_NG + 1; i < n + FC_NG; i++)
			FC_ASSERT_CLOSE(g->dxc[a][i], g->xc[a][i] - g->xc[a][i - 1],
			                1e-12, 1e-15);
		/* the boundary lies half-way between ghost and first centre */
		FC_ASSERT_CLOSE(0.5 * (g->xc[a][-1] + g->xc[a][0]), g->x[a][0],
		                0, 1e-14);
	}
	fc_grid_destroy(&g);
	assert_null(g);
	fc_grid_destroy(&g); /* NULL is fine */
}

static void test_index_and_fields(void **state)
{
	(void)state;
	fc_grid *g = make(5, 4, 3);
	assert_int_equal(g->sx, 5 + 2 * FC_NG + 1);
	assert_int_equal(g->ntot, (size_t)g->sx * g->sy * g->sz);
	assert_int_equal(FC_IDX(g, -FC_NG, -FC_NG, -FC_NG), 0);
	assert_int_equal(FC_IDX(g, 1, 0, 0) - FC_IDX(g, 0, 0, 0), 1);
	assert_int_equal(FC_IDX(g, 0, 1, 0) - FC_IDX(g, 0, 0, 0), g->sx);
	assert_int_equal(FC_IDX(g, 0, 0, 1) - FC_IDX(g, 0, 0, 0),
	                 (size_t)g->sx * g->sy);
	/* a face array has n + 1 entries along its axis */
	assert_int_equal(FC_IDX(g, 5, 0, 0) + 1, FC_IDX(g, 6, 0, 0));
	int lo[3], hi[3];
	fc_grid_owned(g, FC_LOC_FACE_Y, lo, hi);
	assert_int_equal(hi[1], 5);
	assert_int_equal(hi[0], 5);
	fc_grid_owned(g, FC_LOC_CELL, lo, hi);
	assert_int_equal(hi[1], 4);
	double *a;
	FC_ASSERT_OK(fc_grid_alloc(g, &a));
	fc_grid_fill(g, a, 2.5);
	FC_ASSERT_CLOSE(a[g->ntot - 1], 2.5, 0, 0);
	/* one rank: halo exchange leaves the array alone */
	a[FC_IDX(g, -1, 0, 0)] = 7;
	FC_ASSERT_OK(fc_grid_halo(g, FC_LOC_CELL, a));
	FC_ASSERT_CLOSE(a[FC_IDX(g, -1, 0, 0)], 7, 0, 0);
	double v[2] = {1, 2};
	fc_grid_sum(g, v, 2);
	FC_ASSERT_CLOSE(v[1], 2, 0, 0);
	assert_int_equal(fc_grid_sum_long(g, 3), 3);
	assert_int_equal(fc_grid_any(g, 0), 0);
	assert_int_equal(fc_grid_any(g, 1), 1);
	fc_grid_free(&a);
	assert_null(a);
	fc_grid_destroy(&g);
}

static void test_vtk(void **state)
{
	(void)state;
	const char *dir = fc_test_dir("grid");
	fc_grid *g = make(3, 2, 2);
	double *p;
	FC_ASSERT_OK(fc_grid_alloc(g, &p));
	fc_grid_fill(g, p, 1.0);
	fc_grid_vtk_field fl[2] = {{"p", 1, {p, NULL, NULL}},
	                           {"vel", 3, {p, p, p}}};
	FC_ASSERT_OK(fc_grid_write_vtk(g, dir, "t", fl, 2));
	char path[700];
	snprintf(path, sizeof path, "%s/t.vtr", dir);
	char *s;
	size_t n;
	FC_ASSERT_OK(fc_file_read_all(path, &s, &n));
	assert_non_null(strstr(s, "<RectilinearGrid WholeExtent=\"0 3 0 2 0 2\">"));
	assert_non_null(strstr(s, "Name=\"vel\" NumberOfComponents=\"3\""));
	/* 12 cells: p (8 + 96 bytes), vel (8 + 288), x y z (8 + 32, 8 + 24,
	 * 8 + 24) after the "_" */
	const char *us = strstr(s, "<AppendedData encoding=\"raw\">\n_");
	assert_non_null(us);
	size_t data = (size_t)(us - s) + strlen("<AppendedData encoding=\"raw\">\n_");
	size_t end = data + 104 + 296 + 40 + 32 + 32;
	assert_true(n > end);
	assert_memory_equal(s + end, "\n</AppendedData>", 16);
	fc_free(s);
	fc_grid_free(&p);
	fc_grid_destroy(&g);
}

static void test_state(void **state)
{
	(void)state;
	const char *dir = fc_test_dir("grid");
	char path[700];
	snprintf(path, sizeof path, "%s/s.fcs", dir);
	fc_grid *g = make(4, 3, 2);
	double *u, *p, *u2, *p2;
	FC_ASSERT_OK(fc_grid_alloc(g, &u));
	FC_ASSERT_OK(fc_grid_alloc(g, &p));
	FC_ASSERT_OK(fc_grid_alloc(g, &u2));
	FC_ASSERT_OK(fc_grid_alloc(g, &p2));
	for (size_t i = 0; i < g->ntot; i++) {
		u[i] = (double)i;
		p[i] = -(double)i;
		u2[i] = p2[i] = 0;
	}
	fc_grid_state_field w[2] = {{"u", FC_LOC_FACE_X, u}, {"p", FC_LOC_CELL, p}};
	FC_ASSERT_OK(fc_grid_state_write(g, path, w, 2, "iterations 7"));
	fc_grid_state_field r[2] = {{"p", FC_LOC_CELL, p2}, {"u", FC_LOC_FACE_X, u2}};
	char meta[64];
	FC_ASSERT_OK(fc_grid_state_read(g, path, r, 2, meta, sizeof meta));
	assert_string_equal(meta, "iterations 7");
	for (int k = 0; k < 2; k++)
		for (int j = 0; j < 3; j++) {
			for (int i = 0; i <= 4; i++)
				FC_ASSERT_CLOSE(u2[FC_IDX(g, i, j, k)],
				                u[FC_IDX(g, i, j, k)], 0, 0);
			for (int i = 0; i < 4; i++)
				FC_ASSERT_CLOSE(p2[FC_IDX(g, i, j, k)],
				                p[FC_IDX(g, i, j, k)], 0, 0);
		}
	/* ghosts are not part of a state */
	FC_ASSERT_CLOSE(p2[FC_IDX(g, -1, 0, 0)], 0, 0, 0);
	/* another grid, a missing field, a truncated or foreign file */
	fc_grid *h = make(4, 3, 3);
	FC_ASSERT_FAILS(fc_grid_state_read(h, path, r, 2, NULL, 0), FC_ERR_ARG,
	                "4 x 3 x 2 grid");
	fc_grid_destroy(&h);
	fc_grid_state_field miss = {"T", FC_LOC_CELL, p2};
	FC_ASSERT_FAILS(fc_grid_state_read(g, path, &miss, 1, NULL, 0),
	                FC_ERR_ARG, "no field T");
	char *s;
	size_t n;
	FC_ASSERT_OK(fc_file_read_all(path, &s, &n));
	char bad[720];
	snprintf(bad, sizeof bad, "%s/trunc.fcs", dir);
	FILE *fp = fopen(bad, "wb");
	assert_non_null(fp);
	fwrite(s, 1, n - 40, fp);
	fclose(fp);
	FC_ASSERT_FAILS(fc_grid_state_read(g, bad, r, 2, NULL, 0), FC_ERR_PARSE,
	                "truncated");
	fp = fopen(bad, "wb");
	fputs("hello\n", fp);
	fclose(fp);
	FC_ASSERT_FAILS(fc_grid_state_read(g, bad, r, 2, NULL, 0), FC_ERR_PARSE,
	                "not a fruitcool state");
	FC_ASSERT_FAILS(fc_grid_state_read(g, "/nonexistent/x.fcs", r, 2, NULL, 0),
	                FC_ERR_IO, "/nonexistent/x.fcs");
	fc_free(s);
	fc_grid_free(&u);
	fc_grid_free(&p);
	fc_grid_free(&u2);
	fc_grid_free(&p2);
	fc_grid_destroy(&g);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_checks),
		cmocka_unit_test(test_nodes),
		cmocka_unit_test(test_index_and_fields),
		cmocka_unit_test(test_vtk),
		cmocka_unit_test(test_state),
	};
	int rc = cmocka_run_group_tests(tests, NULL, NULL);
	fc_grid_mpi_finalize();
	return rc;
}
