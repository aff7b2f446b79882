/* Immersed boundaries: classification and wall distance of a sphere,
 * checks on bad input (bodies outside the grid, no fluid left, vent holes
 * under three cells), touching bodies, and heat on a tiny case. */
#include "fc_test.h"

#include <math.h>
#include <string.h>

#include "fruitcool/heat.h"
#include "fruitcool/ib.h"
#include "fruitcool/params.h"

static fc_grid *cube_grid(int n, double lo, double len)
{
	fc_grid_opts go;
	fc_grid_opts_default(&go);
	for (int a = 0; a < 3; a++) {
		go.n[a] = n;
		go.lo[a] = lo;
		go.len[a] = len;
	}
	go.nranks = 1;
	fc_grid *g = NULL;
	FC_ASSERT_OK(fc_grid_create(&go, &g));
	return g;
}

static void test_sphere_classify(void **state)
{
	(void)state;
	fc_grid *g = cube_grid(24, -1, 2);
	fc_vec3 c = fc_v3(0.01, -0.02, 0.03);
	double r = 0.5;
	fc_ib *ib;
	FC_ASSERT_OK(fc_ib_create_spheres(g, NULL, 1, &c, &r, NULL, &ib));
	const unsigned char *cls = fc_ib_cell_class(ib);
	const double *wd = fc_ib_wall_distance(ib);
	long nin = 0;
	double derr = 0;
	for (int k = 0; k < g->n[2]; k++)
		for (int j = 0; j < g->n[1]; j++)
			for (int i = 0; i < g->n[0]; i++) {
				size_t P = FC_IDX(g, i, j, k);
				fc_vec3 x = fc_v3(g->xc[0][i], g->xc[1][j], g->xc[2][k]);
				double d = fc_v3_norm(fc_v3_sub(x, c)) - r;
				assert_int_equal(cls[P] == 1, d < 0);
				nin += cls[P] == 1;
				if (d > 0 && d < 0.2)
					derr = fmax(derr, fabs(wd[P] - d));
			}
	/* the exact distance in the band */
	assert_true(derr < 1e-12);
	/* the cells inside hold the sphere's volume to a few per cent */
	double hv = pow(2.0 / 24, 3);
	FC_ASSERT_CLOSE(nin * hv, 4.0 / 3 * FC_PI * r * r * r, 0.05, 0);
	int n;
	const fc_ib_wall_cell *wc = fc_ib_wall_cells(ib, &n);
	assert_true(n > 0);
	for (int q = 0; q < n; q++) {
		assert_true(wc[q].dist > 0 && wc[q].dist < 2.0 / 24 * 1.8);
		FC_ASSERT_CLOSE(fc_v3_norm(wc[q].n), 1, 1e-12, 0);
		assert_int_equal(wc[q].body_id, 1);
	}
	const fc_ib_link *l = fc_ib_scalar_links(ib, &n);
	for (int q = 0; q < n; q++) {
		/* the default: the distance to the cut cell's fluid centroid */
		assert_true(l[q].theta >= 0.25 && l[q].theta <= 1);
		FC_ASSERT_CLOSE(fc_v3_norm(fc_v3_sub(l[q].xw, c)), r, 1e-9, 0);
	}
	/* the same links measured to the cell centres (Shortley-Weller):
	 * the same wall points, theta' = (theta + 1/2)/2 below 1/2 */
	fc_ib_opts o;
	fc_ib_opts_default(&o);
	o.scalar_centroid = 0;
	fc_ib *ibn;
	FC_ASSERT_OK(fc_ib_create_spheres(g, NULL, 1, &c, &r, &o, &ibn));
	int nn, nsmall = 0;
	const fc_ib_link *ln = fc_ib_scalar_links(ibn, &nn);
	assert_int_equal(nn, n);
	for (int q = 0; q < n; q++) {
		assert_true(ln[q].P == l[q].P && ln[q].axis == l[q].axis &&
		            ln[q].side == l[q].side);
		assert_true(fc_v3_norm(fc_v3_sub(ln[q].xw, l[q].xw)) < 1e-15);
		FC_ASSERT_CLOSE(l[q].theta, fc_ib_centroid_theta(ln[q].theta),
		                1e-15, 0);
		nsmall += ln[q].theta < 0.25;
	}
	assert_true(nsmall > 0);
	/* continuous at 1/2, a quarter at the wall */
	FC_ASSERT_CLOSE(fc_ib_centroid_theta(0.5 - 1e-12), 0.5, 1e-11, 0);
	FC_ASSERT_CLOSE(fc_ib_centroid_theta(0), 0.25, 0, 0);
	fc_ib_destroy(&ibn);
	fc_ib_destroy(&ib);
	assert_null(ib);
	fc_grid_destroy(&g);
}

static void test_bad_input(void **state)
{
	(void)state;
	fc_grid *g = cube_grid(8, 0, 1);
	fc_ib *ib = NULL;
	fc_vec3 c = fc_v3(0.95, 0.5, 0.5);
	double r = 0.2;
	FC_ASSERT_FAILS(fc_ib_create_spheres(g, NULL, 1, &c, &r, NULL, &ib),
	                FC_ERR_ARG, "reaches outside the grid");
	assert_null(ib);
	/* a sphere that swallows the grid */
	c = fc_v3(0.5, 0.5, 0.5);
	r = 5;
	fc_ib_opts o;
	fc_ib_opts_default(&o);
	o.allow_outside = 1;
	FC_ASSERT_FAILS(fc_ib_create_spheres(g, NULL, 1, &c, &r, &o, &ib),
	                FC_ERR_ARG, "no fluid cell is left");
	o.theta_min = 0;
	r = 0.1;
	FC_ASSERT_FAILS(fc_ib_create_spheres(g, NULL, 1, &c, &r, &o, &ib),
	                FC_ERR_ARG, "theta_min");
	/* the scalar wall distance from the case file */
	fc_params p;
	fc_params_default(&p);
	FC_ASSERT_OK(fc_ib_opts_from_params(&p, &o));
	assert_int_equal(o.scalar_centroid, 1);
	FC_ASSERT_OK(fc_params_set(&p, "ib.scalar_wall=node"));
	FC_ASSERT_OK(fc_ib_opts_from_params(&p, &o));
	assert_int_equal(o.scalar_centroid, 0);
	FC_ASSERT_OK(fc_params_set(&p, "ib.scalar_wall=middle"));
	FC_ASSERT_FAILS(fc_ib_opts_from_params(&p, &o), FC_ERR_ARG,
	                "ib.scalar_wall");
	fc_grid_destroy(&g);
}

static int nwarn;
static char lastwarn[512];
static void sink(void *user, fc_log_level level, const char *msg, int n)
{
	(void)user;
	(void)n;
	if (level == FC_LOG_WARN) {
		nwarn++;
		snprintf(lastwarn, sizeof lastwarn, "%s", msg);
	}
}

static void test_small_hole(void **state)
{
	(void)state;
	fc_package *p;
	FC_ASSERT_OK(fc_package_create_preset("open-box", &p));
	FC_ASSERT_OK(fc_package_set_box(p, 0.16, 0.12, 0.10, 0.004));
	fc_package_clear_holes(p, -1);
	int w;
	fc_hole h;
	FC_ASSERT_OK(fc_hole_parse("x- circle 60 50 10 10", &w, &h));
	FC_ASSERT_OK(fc_package_add_hole(p, w, &h));
	fc_grid_opts go;
	fc_grid_opts_default(&go);
	go.lo[0] = -0.04;
	go.len[0] = 0.24;
	go.len[1] = 0.12;
	go.len[2] = 0.10;
	go.n[0] = 48;
	go.n[1] = 24;
	go.n[2] = 20;
	go.nranks = 1;
	fc_grid *g;
	FC_ASSERT_OK(fc_grid_create(&go, &g));
	fc_log_set_sink(sink, NULL);
	nwarn = 0;
	fc_ib *ib = NULL;
	fc_status s = fc_ib_create_spheres(g, p, 0, NULL, NULL, NULL, &ib);
	fc_log_set_sink(NULL, NULL);
	FC_ASSERT_OK(s);
	assert_int_equal(nwarn, 1);
	assert_non_null(strstr(lastwarn, "vent hole 1 of wall x-"));
	fc_ib_counts cn;
	fc_ib_get_counts(ib, &cn);
	assert_true(cn.solid_board > 0);
	fc_ib_destroy(&ib);
	fc_grid_destroy(&g);
	fc_package_destroy(&p);
}

static void test_touching(void **state)
{
	(void)state;
	/* two spheres touching, and one touching the grid's side: no crash,
	 * all links well formed, the gap cells between them are pockets or
	 * fluid, never undefined */
	fc_grid *g = cube_grid(20, 0, 1);
	fc_vec3 c[2] = {fc_v3(0.3, 0.5, 0.5), fc_v3(0.7, 0.5, 0.5)};
	double r[2] = {0.2, 0.2};
	fc_ib *ib;
	FC_ASSERT_OK(fc_ib_create_spheres(g, NULL, 2, c, r, NULL, &ib));
	int n;
	const fc_ib_link *l = fc_ib_scalar_links(ib, &n);
	assert_true(n > 0);
	int seen[2] = {0, 0};
	for (int q = 0; q < n; q++) {
		assert_true(l[q].body == 0 || l[q].body == 1);
		seen[l[q].body] = 1;
		assert_true(l[q].theta >= 0.02 && l[q].theta <= 1);
	}
	assert_true(seen[0] && seen[1]);
	fc_ib_destroy(&ib);
	fc_grid_destroy(&g);
}

static void test_psat(void **state)
{
	(void)state;
	/* Magnus: 611.2 Pa at 0 degC (WMO 611.2), 2339 Pa at 20 degC */
	FC_ASSERT_CLOSE(fc_heat_psat(0), 610.94, 1e-12, 0);
	FC_ASSERT_CLOSE(fc_heat_psat(20), 2339, 0.003, 0);
	FC_ASSERT_CLOSE(fc_heat_vapour_density(1, 20), 0.01729, 0.005, 0);
}

/* A sphere off the centre of a cube with an inlet and an outlet face and
 * no flow: the pure-conduction case of the heat tests. */
static void still(void *user, const double x[3], double vel[3])
{
	(void)user;
	(void)x;
	vel[0] = vel[1] = vel[2] = 0;
}

/* The conduction sphere: grid, a flow at rest and one sphere body. */
typedef struct conduction {
	fc_grid *g;
	fc_flow *f;
	fc_ib *ib;
} conduction;

static void conduction_sphere(conduction *c)
{
	c->g = cube_grid(16, -1, 2);
	fc_flow_opts fo;
	fc_flow_opts_default(&fo);
	fo.bc[0][0].type = FC_BC_INLET;
	fo.bc[0][1].type = FC_BC_OUTLET;
	FC_ASSERT_OK(fc_flow_create(c->g, &fo, &c->f));
	/* no flow: the inlet (a value side for the scalars) at rest, not at
	 * the default velocity, which would enter cells at rest */
	FC_ASSERT_OK(fc_flow_set_profile(c->f, 0, 0, still, NULL));
	fc_vec3 cen = fc_v3(0.03, 0.01, -0.02);
	double r = 0.45;
	FC_ASSERT_OK(fc_ib_create_spheres(c->g, NULL, 1, &cen, &r, NULL, &c->ib));
	FC_ASSERT_OK(fc_ib_attach(c->ib, c->f));
}

static void conduction_free(conduction *c)
{
	fc_ib_destroy(&c->ib);
	fc_flow_destroy(&c->f);
	fc_grid_destroy(&c->g);
}

/* Heat on a sphere with a per-triangle wall temperature: a uniform one
 * reproduces the isothermal solve, the solution is linear in the wall
 * excess (superposition of two non-uniform patterns), and a warm start
 * converges to the same fluxes. Pure conduction to an inlet face (no
 * flow). */
/* Heat options of the conduction sphere: inlet 0, fruit 1, the residual
 * and flow tolerances given, 4000 iterations at most. */
static void conduction_opts(fc_heat_opts *ho, double tol, double qtol)
{
	fc_heat_opts_default(ho);
	ho->t_in = 0;
	ho->t_fruit = 1;
	ho->tol = tol;
	ho->qtol = qtol;
	ho->max_iter = 4000;
}

static void heat_run(fc_flow *f, const fc_ib *ib, const double *tw,
                     const double *start, fc_heat_result **hr)
{
	fc_heat_opts ho;
	conduction_opts(&ho, 1e-12, 1e-12);
	ho.vapour = tw ? 0 : 1;
	ho.tri_t_wall = tw;
	ho.t_start = start;
	FC_ASSERT_OK(fc_heat_solve(f, ib, &ho, hr));
}

/* The heat flows' sampling interval (fc_heat_opts.q_every): a solve warm-
 * started from the converged field stops after 3 iterations when they are
 * sampled every iteration, after 30 at the default 10, with the same heat
 * flow; a solve from the inlet temperature gives it too. */
static void test_heat_q_every(void **state)
{
	(void)state;
	conduction c;
	conduction_sphere(&c);
	fc_flow *f = c.f;
	const fc_ib *ib = c.ib;
	fc_heat_opts ho;
	conduction_opts(&ho, 1e-10, 1e-9);
	ho.vapour = 0;
	fc_heat_result *h0, *h10, *h1;
	FC_ASSERT_OK(fc_heat_solve(f, ib, &ho, &h0));
	ho.t_start = h0->T;
	FC_ASSERT_OK(fc_heat_solve(f, ib, &ho, &h10));
	ho.q_every = 1;
	FC_ASSERT_OK(fc_heat_solve(f, ib, &ho, &h1));
	assert_true(h10->iterations >= 29);
	assert_true(h1->iterations <= 3);
	FC_ASSERT_CLOSE(h10->q, h0->q, 1e-8, 0);
	FC_ASSERT_CLOSE(h1->q, h0->q, 1e-8, 0);
	fc_heat_result_destroy(&h0);
	fc_heat_result_destroy(&h10);
	fc_heat_result_destroy(&h1);
	conduction_free(&c);
}

/* A flat wall: the top of a sphere of radius 1e9 m at y_w = -0.6 (a sag
 * of 5e-10 m across the box, and a body 1.6e10 cells wide, more than an
 * int counts, whose surface bins must stay few), air at rest above it up
 * to the inlet face y = 1 at T = 0, the other sides adiabatic (an outlet
 * at x-high without flow among them). Conduction through the layer is
 * linear, which Shortley-Weller links (ib.scalar_wall = node) reproduce
 * exactly: the heat flow is k A / H to round-off, and the triangles carry
 * all of it. */
static void test_heat_flat_wall(void **state)
{
	(void)state;
	fc_grid *g = cube_grid(16, -1, 2);
	fc_flow_opts fo;
	fc_flow_opts_default(&fo);
	fo.bc[0][0].type = FC_BC_SYMMETRY; /* the x-high outlet stays: a
	                                     * pressure level, nothing flows */
	fo.bc[1][1].type = FC_BC_INLET;
	fo.bc[1][1].vel[1] = -1e-12; /* entering; the profile stops it */
	fo.init[0] = fo.init[1] = fo.init[2] = 0;
	fc_flow *f = NULL;
	FC_ASSERT_OK(fc_flow_create(g, &fo, &f));
	FC_ASSERT_OK(fc_flow_set_profile(f, 1, 1, still, NULL));
	const double R = 1e9, yw = -0.6;
	fc_vec3 cen = fc_v3(0, yw - R, 0);
	fc_ib_opts io;
	fc_ib_opts_default(&io);
	io.allow_outside = 1;
	io.scalar_centroid = 0;
	fc_ib *ib = NULL;
	FC_ASSERT_OK(fc_ib_create_spheres(g, NULL, 1, &cen, &R, &io, &ib));
	FC_ASSERT_OK(fc_ib_attach(ib, f));
	fc_heat_opts ho;
	conduction_opts(&ho, 1e-13, 1e-12);
	ho.vapour = 0;
	fc_heat_result *hr = NULL;
	FC_ASSERT_OK(fc_heat_solve(f, ib, &ho, &hr));
	double q = ho.k * 2 * 2 * 1.0 / (1 - yw);
	FC_ASSERT_CLOSE(hr->heat.fruit, q, 1e-7, 0);
	double tri = 0;
	for (int t = 0; t < hr->ntri_total; t++)
		tri += hr->tri_q[t] * hr->tri_area[t];
	FC_ASSERT_CLOSE(tri, hr->heat.fruit, 1e-9, 0);
	fc_heat_result_destroy(&hr);
	fc_ib_destroy(&ib);
	fc_flow_destroy(&f);
	fc_grid_destroy(&g);
}

/* A wall law for the floor test: half the molecular diffusivity k/c_p
 * of the options `user` on every link. */
static double half_gamma(void *user, const fc_ib_link *l, double y, double Pr)
{
	(void)l;
	(void)y;
	(void)Pr;
	const fc_heat_opts *ho = user;
	return 0.5 * ho->k / ho->cp;
}

/* fc_heat_opts.wall_floor: a link under a wall law keeps at least that
 * fraction of its laminar conductance. With a law at half the laminar
 * value (no flow, so the laminar D is the molecular k/c_p), the whole
 * floor gives the laminar solve exactly, none of it the
 * law's, and a floor of 0.75 lies between them. */
static void test_heat_wall_floor(void **state)
{
	(void)state;
	conduction c;
	conduction_sphere(&c);
	fc_flow *f = c.f;
	const fc_ib *ib = c.ib;
	fc_heat_opts ho;
	conduction_opts(&ho, 1e-11, 1e-10);
	ho.vapour = 0;
	fc_heat_result *h0, *h1, *h75, *hn;
	FC_ASSERT_OK(fc_heat_solve(f, ib, &ho, &h0));
	ho.wall_gamma = half_gamma;
	ho.wall_user = &ho;
	FC_ASSERT_CLOSE(ho.wall_floor, FC_IB_WALL_FLOOR, 0, 0); /* the default */
	ho.wall_floor = 1;
	FC_ASSERT_OK(fc_heat_solve(f, ib, &ho, &h1));
	ho.wall_floor = 0.75;
	FC_ASSERT_OK(fc_heat_solve(f, ib, &ho, &h75));
	ho.wall_floor = 0;
	FC_ASSERT_OK(fc_heat_solve(f, ib, &ho, &hn));
	FC_ASSERT_CLOSE(h1->q, h0->q, 1e-8, 0);
	/* halving every wall conductance in series with the air's: less
	 * heat, but more than half */
	assert_true(hn->q < 0.99 * h0->q);
	assert_true(hn->q > 0.5 * h0->q);
	assert_true(h75->q > hn->q * 1.001);
	assert_true(h75->q < h0->q * 0.999);
	fc_heat_result_destroy(&h0);
	fc_heat_result_destroy(&h1);
	fc_heat_result_destroy(&h75);
	fc_heat_result_destroy(&hn);
	conduction_free(&c);
}

static void test_heat_wall_pattern(void **state)
{
	(void)state;
	conduction c;
	conduction_sphere(&c);
	fc_flow *f = c.f;
	const fc_ib *ib = c.ib;
	const fc_mesh *m = fc_ib_body_mesh(ib, 0);
	int nt = m->nt;
	double *tu = fc_calloc((size_t)nt, sizeof *tu);
	double *ta = fc_calloc((size_t)nt, sizeof *ta);
	double *tb = fc_calloc((size_t)nt, sizeof *tb);
	double *tab = fc_calloc((size_t)nt, sizeof *tab);
	assert_non_null(tu && ta && tb && tab);
	for (int t = 0; t < nt; t++) {
		fc_vec3 n = fc_mesh_tri_normal(m, t);
		tu[t] = 1;
		ta[t] = 1 + 0.5 * n.x;
		tb[t] = 0.3 - 0.2 * n.y * n.z;
		tab[t] = ta[t] + tb[t];
	}
	fc_heat_result *h0, *hu, *ha, *hb, *hab, *hw;
	heat_run(f, ib, NULL, NULL, &h0);
	heat_run(f, ib, tu, NULL, &hu);
	/* uniform: the isothermal result, triangle by triangle */
	FC_ASSERT_CLOSE(hu->q, h0->q, 1e-10, 0);
	FC_ASSERT_CLOSE(hu->h_mean, h0->h_mean, 1e-10, 0);
	for (int t = 0; t < nt; t++)
		FC_ASSERT_CLOSE(hu->tri_q[t], h0->tri_q[t], 1e-9, 1e-12);
	/* superposition: q(a) + q(b) = q(a + b) for every triangle */
	heat_run(f, ib, ta, NULL, &ha);
	heat_run(f, ib, tb, NULL, &hb);
	heat_run(f, ib, tab, NULL, &hab);
	assert_true(ha->q > hb->q && hb->q > 0);
	FC_ASSERT_CLOSE(ha->q + hb->q, hab->q, 1e-8, 0);
	double qmax = 0, err = 0;
	for (int t = 0; t < nt; t++) {
		qmax = fmax(qmax, fabs(hab->tri_q[t]));
		err = fmax(err, fabs(ha->tri_q[t] + hb->tri_q[t] - hab->tri_q[t]));
	}
	assert_true(err < 1e-7 * qmax);
	/* the pattern matters: the hot front gives more than its mean */
	assert_true(fabs(ha->q - hu->q) > 1e-3 * hu->q);
	/* h per triangle against the triangle's own wall temperature */
	for (int t = 0; t < nt; t++)
		FC_ASSERT_CLOSE(ha->tri_h[t] * ta[t], ha->tri_q[t], 1e-12, 1e-14);
	/* a warm start from another field converges to the same */
	heat_run(f, ib, ta, hb->T, &hw);
	FC_ASSERT_CLOSE(hw->q, ha->q, 1e-8, 0);
	/* the balance holds with the pattern */
	assert_true(fabs(ha->heat.imbalance) < 1e-6);
	fc_heat_result_destroy(&h0);
	fc_heat_result_destroy(&hu);
	fc_heat_result_destroy(&ha);
	fc_heat_result_destroy(&hb);
	fc_heat_result_destroy(&hab);
	fc_heat_result_destroy(&hw);
	fc_free(tu);
	fc_free(ta);
	fc_free(tb);
	fc_free(tab);
	conduction_free(&c);
}

/* The stopping test of the heat solve estimates how far the fruit's flows
 * may still move: pure conduction from a sphere under one line sweep per
 * iteration converges slowly (about 0.83 per 10 iterations), and a solve
 * stopped at qtol = 1e-4 must lie within 2 qtol of the solve run to 1e-12,
 * in well under half its iterations. (It stops at 539 of 1559 iterations
 * with 0.9e-4; the former test, the change over 10 iterations below qtol,
 * stopped at 450 with 4.6e-4.) */
static void test_heat_stop_estimate(void **state)
{
	(void)state;
	conduction c;
	conduction_sphere(&c);
	fc_flow *f = c.f;
	const fc_ib *ib = c.ib;
	/* one sweep per iteration: a slow mode (about 0.8 per 10 iterations) */
	fc_heat_opts ho;
	conduction_opts(&ho, 1, 1e-12); /* the residual never stops it here */
	ho.sweeps = 1;
	ho.krylov = 0; /* the plain sweeps: GMRES has no slow mode here */
	ho.quiet = 1;
	fc_heat_result *href, *h;
	FC_ASSERT_OK(fc_heat_solve(f, ib, &ho, &href));
	ho.qtol = 1e-4;
	FC_ASSERT_OK(fc_heat_solve(f, ib, &ho, &h));
	assert_true(h->iterations < href->iterations / 2);
	FC_ASSERT_CLOSE(h->q, href->q, 2e-4, 0);
	FC_ASSERT_CLOSE(h->m, href->m, 2e-4, 0);
	/* and not trivially: the first iterations are far from it */
	ho.max_iter = 20;
	fc_heat_result *h20;
	FC_ASSERT_OK(fc_heat_solve(f, ib, &ho, &h20));
	assert_true(fabs(h20->q - href->q) > 1e-3 * href->q);
	fc_heat_result_destroy(&href);
	fc_heat_result_destroy(&h);
	fc_heat_result_destroy(&h20);
	conduction_free(&c);
}

/* GMRES under either preconditioner (the line sweeps; hypre's PFMG, the
 * default where hypre is built in) and the plain sweeps reach the same
 * fluxes on the conduction sphere, GMRES in a fraction of the outer
 * iterations. */
static void test_heat_krylov(void **state)
{
	(void)state;
	conduction c;
	conduction_sphere(&c);
	fc_flow *f = c.f;
	const fc_ib *ib = c.ib;
	fc_heat_opts ho;
	conduction_opts(&ho, 1e-12, 1e-9);
	fc_heat_result *hk, *hs;
	ho.krylov = 0;
	FC_ASSERT_OK(fc_heat_solve(f, ib, &ho, &hs));
	ho.krylov = 20;
	for (int pc = FC_SPRECOND_LINES; pc <= FC_SPRECOND_PFMG; pc++) {
		if (pc == FC_SPRECOND_PFMG && !fc_grid_have_mpi())
			break;
		ho.precond = pc;
		FC_ASSERT_OK(fc_heat_solve(f, ib, &ho, &hk));
		FC_ASSERT_CLOSE(hk->q, hs->q, 1e-7, 0);
		FC_ASSERT_CLOSE(hk->m, hs->m, 1e-7, 0);
		assert_true(hk->iterations * 5 < hs->iterations);
		assert_true(fabs(hk->heat.imbalance) < 1e-7);
		fc_heat_result_destroy(&hk);
	}
	fc_heat_result_destroy(&hs);
	ho.krylov = -1;
	FC_ASSERT_FAILS(fc_heat_solve(f, ib, &ho, &hk), FC_ERR_ARG, "positive");
	ho.krylov = 20;
	ho.precond = 7;
	FC_ASSERT_FAILS(fc_heat_solve(f, ib, &ho, &hk), FC_ERR_ARG, "positive");
	/* the memory each solver adds: the basis under the sweeps (22
	 * fields), hypre's arrays more */
	ho.vapour = 1;
	ho.krylov = 0;
	double b0 = fc_heat_bytes_per_cell(&ho);
	ho.krylov = 20;
	ho.precond = FC_SPRECOND_LINES;
	double bl = fc_heat_bytes_per_cell(&ho);
	FC_ASSERT_CLOSE(bl - b0, 8 * 22.0, 1e-12, 0);
	ho.precond = FC_SPRECOND_PFMG;
	assert_true(fc_heat_bytes_per_cell(&ho) > bl);
	conduction_free(&c);
}

/* A flow whose mass fluxes do not balance (a sink in the middle of the
 * stream): the conservative steady heat equation has no bounded solution
 * there; the solve detects it, drops the continuity sinks and stays
 * within the maximum principle. */
/* Nodes of one axis: cells of h over [0, a], then growing by q to len. */
static int graded_nodes(double a, double h, double q, double len, double *x)
{
	int n = 0;
	x[n++] = 0;
	double w = h;
	while (x[n - 1] < len - 1e-12) {
		if (x[n - 1] >= a - 1e-12)
			w *= q;
		double nx = x[n - 1] + w;
		x[n++] = nx > len - 0.5 * w ? len : nx;
	}
	return n - 1;
}

/* hypre's PCG on the pressure matrix of a sphere on a graded grid (the
 * sphere-re100 setting, coarse): every solve reaches its tolerance. With
 * red-black Gauss-Seidel in the PFMG preconditioner most of these solves
 * broke down at their first iteration and left p' = 0. */
static void test_pressure_solves_graded(void **state)
{
	(void)state;
	if (!fc_grid_have_mpi())
		skip();
	double xs[3][128];
	fc_grid_opts go;
	fc_grid_opts_default(&go);
	int n0 = graded_nodes(0.65, 1.0 / 8, 1.12, 12, xs[0]);
	for (int q = 0; q <= n0; q++)
		xs[0][q] -= 4;
	go.n[0] = n0;
	go.nodes[0] = xs[0];
	for (int a = 1; a < 3; a++) {
		go.n[a] = graded_nodes(0.65, 1.0 / 8, 1.12, 4, xs[a]);
		go.nodes[a] = xs[a];
	}
	for (int a = 0; a < 3; a++) {
		go.lo[a] = xs[a][0];
		go.len[a] = xs[a][go.n[a]] - xs[a][0];
		go.stretch[a] = 1;
	}
	go.nranks = 1;
	fc_grid *g;
	FC_ASSERT_OK(fc_grid_create(&go, &g));
	fc_flow_opts fo;
	fc_flow_opts_default(&fo);
	fo.mu = 0.01;
	fo.bc[0][0].type = FC_BC_INLET;
	fo.bc[0][0].vel[0] = 1;
	fo.bc[0][1].type = FC_BC_OUTLET;
	fo.init[0] = 1;
	fo.max_iter = 40;
	fo.psolver = FC_PSOLVER_HYPRE_PCG;
	fc_flow *f;
	FC_ASSERT_OK(fc_flow_create(g, &fo, &f));
	fc_vec3 c = fc_v3(0, 0, 0);
	double r = 0.5;
	fc_ib_opts io;
	fc_ib_opts_default(&io);
	io.allow_outside = 1;
	fc_ib *ib;
	FC_ASSERT_OK(fc_ib_create_spheres(g, NULL, 1, &c, &r, &io, &ib));
	FC_ASSERT_OK(fc_ib_attach(ib, f));
	fc_flow_stats st;
	FC_ASSERT_OK(fc_flow_solve(f, &st));
	assert_int_equal(st.iterations, 40);
	assert_int_equal(st.p_unconverged, 0);
	fc_ib_destroy(&ib);
	fc_flow_destroy(&f);
	fc_grid_destroy(&g);
}

/* heat.scheme: MUSCL by default, the flow's on request, any of the flow's
 * names, and an error naming the key for anything else */
static void test_heat_scheme_params(void **state)
{
	(void)state;
	fc_params p;
	fc_params_default(&p);
	fc_heat_opts o;
	FC_ASSERT_OK(fc_heat_opts_from_params(&p, &o));
	assert_int_equal(o.scheme, FC_SCHEME_MUSCL);
	FC_ASSERT_OK(fc_params_set(&p, "heat.scheme=flow"));
	FC_ASSERT_OK(fc_heat_opts_from_params(&p, &o));
	assert_int_equal(o.scheme, -1);
	FC_ASSERT_OK(fc_params_set(&p, "heat.scheme=limited-linear"));
	FC_ASSERT_OK(fc_heat_opts_from_params(&p, &o));
	assert_int_equal(o.scheme, FC_SCHEME_LIMITED_LINEAR);
	FC_ASSERT_OK(fc_params_set(&p, "heat.scheme=quick"));
	FC_ASSERT_FAILS(fc_heat_opts_from_params(&p, &o), FC_ERR_ARG,
	                "heat.scheme = 'quick'");
}

static void test_heat_unbalanced_flow(void **state)
{
	(void)state;
	fc_grid *g = cube_grid(16, -1, 2);
	fc_flow_opts fo;
	fc_flow_opts_default(&fo);
	fo.bc[0][0].type = FC_BC_INLET;
	fo.bc[0][0].vel[0] = 1;
	fo.bc[0][1].type = FC_BC_OUTLET;
	fo.init[0] = 1;
	fo.mu = 1e-5;
	fc_flow *f;
	FC_ASSERT_OK(fc_flow_create(g, &fo, &f));
	/* the x faces past the sphere carry less and less flow: every cell
	 * there is a sink (each one would multiply the heat it receives by
	 * 2.5 in the conservative form) */
	double *u = fc_flow_get(f, FC_FLOW_U);
	for (int k = 0; k < g->n[2]; k++)
		for (int j = 0; j < g->n[1]; j++)
			for (int i = 6; i <= g->n[0]; i++)
				u[FC_IDX_RAW(g, i, j, k)] = pow(0.4, i - 5);
	FC_ASSERT_OK(fc_flow_fields_changed(f));
	fc_vec3 c = fc_v3(-0.5, 0, 0);
	double r = 0.3;
	fc_ib *ib;
	FC_ASSERT_OK(fc_ib_create_spheres(g, NULL, 1, &c, &r, NULL, &ib));
	FC_ASSERT_OK(fc_ib_attach(ib, f));
	fc_heat_opts ho;
	fc_heat_opts_default(&ho);
	ho.vapour = 0;
	ho.t_in = 0;
	ho.t_fruit = 1;
	ho.max_iter = 3000;
	/* on this flow (a sink in every cell, then projected) the deferred
	 * correction of heat.scheme's default, MUSCL, converges slowly: 3000
	 * iterations leave the balance at 3e-3 (docs/heat.md); what is
	 * checked here is the projection, under the limited-linear scheme */
	ho.scheme = FC_SCHEME_LIMITED_LINEAR;
	ho.project = 0; /* transport on the unbalanced flow as it is */
	fc_heat_result *hr;
	FC_ASSERT_OK(fc_heat_solve(f, ib, &ho, &hr));
	assert_int_equal(hr->bounded, 1);
	const unsigned char *cls = fc_ib_cell_class(ib);
	for (int k = 0; k < g->n[2]; k++)
		for (int j = 0; j < g->n[1]; j++)
			for (int i = 0; i < g->n[0]; i++) {
				size_t P = FC_IDX(g, i, j, k);
				if (cls[P])
					continue;
				assert_true(hr->T[P] > -1e-6 && hr->T[P] < 1 + 1e-6);
			}
	assert_true(hr->q > 0);
	/* projected first (the default), the same flow's mass error is gone:
	 * the conservative form is bounded and the balance closes */
	ho.project = 1;
	/* the balance closes to what the solve converged: heat.flux_tol 1e-5
	 * stopped it at an imbalance of 1.4e-6 (the default solve ran all
	 * 3000 iterations, held by a limiter cycle, before the relaxation
	 * that breaks such cycles) */
	ho.qtol = 1e-8;
	fc_heat_result *hp;
	FC_ASSERT_OK(fc_heat_solve(f, ib, &ho, &hp));
	assert_int_equal(hp->bounded, 0);
	assert_true(fabs(hp->heat.imbalance) < 1e-6);
	assert_true(fabs(hr->heat.imbalance) > 1e-2); /* it did not, before */
	for (int k = 0; k < g->n[2]; k++)
		for (int j = 0; j < g->n[1]; j++)
			for (int i = 0; i < g->n[0]; i++) {
				size_t P = FC_IDX(g, i, j, k);
				if (!cls[P])
					assert_true(hp->T[P] > -1e-6 && hp->T[P] < 1 + 1e-6);
			}
	fc_heat_result_destroy(&hp);
	fc_heat_result_destroy(&hr);
	fc_ib_destroy(&ib);
	fc_flow_destroy(&f);
	fc_grid_destroy(&g);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_sphere_classify),
		cmocka_unit_test(test_bad_input),
		cmocka_unit_test(test_small_hole),
		cmocka_unit_test(test_touching),
		cmocka_unit_test(test_psat),
		cmocka_unit_test(test_heat_wall_pattern),
		cmocka_unit_test(test_heat_q_every),
		cmocka_unit_test(test_heat_wall_floor),
		cmocka_unit_test(test_heat_flat_wall),
		cmocka_unit_test(test_heat_stop_estimate),
		cmocka_unit_test(test_heat_krylov),
		cmocka_unit_test(test_heat_scheme_params),
		cmocka_unit_test(test_heat_unbalanced_flow),
		cmocka_unit_test(test_pressure_solves_graded),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
