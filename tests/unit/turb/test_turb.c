/* turb: the wall laws (Kader's check values, limits, inversions), option
 * checks and case-file parsing, inlet values, and the model on a tiny
 * channel: wall distance, positivity, the laminar switch, the restart. */
#include "fc_test.h"

#include "turb/turb_impl.h"

#include <string.h>

static void test_tplus_kader(void **state)
{
	(void)state;
	/* physics.md: T+ = 0.735, 3.134, 11.08, 13.86 at y+ = 1, 5, 30, 100,
	 * Pr 0.7362 */
	const double yp[4] = {1, 5, 30, 100}, tp[4] = {0.735, 3.134, 11.08, 13.86};
	for (int q = 0; q < 4; q++)
		FC_ASSERT_CLOSE(fc_wall_tplus(yp[q], 0.7362), tp[q], 1e-3, 0);
	/* viscous sublayer: T+ = Pr y+ */
	FC_ASSERT_CLOSE(fc_wall_tplus(0.01, 0.71), 0.71 * 0.01, 1e-6, 0);
	FC_ASSERT_CLOSE(fc_wall_tplus(0, 0.71), 0.0, 0, 0);
}

static void test_uplus(void **state)
{
	(void)state;
	/* u+ = y+ in the sublayer, the log law (kappa 0.41, B 5.5) far out */
	FC_ASSERT_CLOSE(fc_wall_uplus(0.1), 0.1, 1e-4, 0);
	FC_ASSERT_CLOSE(fc_wall_uplus(1000), log(1000) / 0.41 + 5.5, 1e-3, 0);
	FC_ASSERT_CLOSE(fc_wall_duplus(0.01), 1.0, 1e-3, 0);
	FC_ASSERT_CLOSE(fc_wall_duplus(1000), 1 / (0.41 * 1000), 2e-2, 0);
	/* monotone and finite everywhere */
	double prev = 0;
	for (double y = 1e-3; y < 1e8; y *= 1.3) {
		double u = fc_wall_uplus(y);
		assert_true(isfinite(u) && u > prev);
		prev = u;
	}
}

static void test_utau(void **state)
{
	(void)state;
	const double nu = 1.5e-5;
	for (double U = 1e-3; U < 1e4; U *= 3.7)
		for (double y = 1e-6; y < 1; y *= 10) {
			double ut = fc_wall_utau(y, U, nu);
			assert_true(isfinite(ut) && ut > 0);
			/* it inverts the law */
			FC_ASSERT_CLOSE(ut * fc_wall_uplus(y * ut / nu), U, 1e-9, 0);
			/* the slope at the known u+ is the slope at y+ */
			FC_ASSERT_CLOSE(fc_wall_duplus_at(U / ut),
			                fc_wall_duplus(y * ut / nu), 1e-9, 0);
			/* the wall viscosity is mu y+ / u+(y+) of the law */
			double yp = y * ut / nu;
			FC_ASSERT_CLOSE(fc_wall_mu_eff(y, U, 1.2, 1.2 * nu),
			                fmax(1.2 * nu, 1.2 * nu * yp / fc_wall_uplus(yp)),
			                1e-9, 0);
		}
	FC_ASSERT_CLOSE(fc_wall_utau(0.01, 0, nu), 0.0, 0, 0);
	/* effective viscosity: mu in the sublayer, tau_w y / U in general */
	double mu = 1.8e-5, rho = 1.2;
	FC_ASSERT_CLOSE(fc_wall_mu_eff(1e-6, 0.01, rho, mu), mu, 1e-3, 0);
	double y = 0.01, U = 10, ut = fc_wall_utau(y, U, mu / rho);
	FC_ASSERT_CLOSE(fc_wall_mu_eff(y, U, rho, mu) * U / y, rho * ut * ut,
	                1e-9, 0);
	/* wall diffusivity: mu / Pr in the sublayer, rho u_tau y / T+ */
	FC_ASSERT_CLOSE(fc_wall_gamma_eff(1e-7, 0.1, rho, mu, 0.71), mu / 0.71,
	                1e-3, 0);
	double yp = y * ut * rho / mu;
	FC_ASSERT_CLOSE(fc_wall_gamma_eff(y, ut, rho, mu, 0.71),
	                rho * ut * y / fc_wall_tplus(yp, 0.71), 1e-12, 0);
	FC_ASSERT_CLOSE(fc_wall_h(y, U, rho, mu, 1005, 0.71),
	                1005 * fc_wall_gamma_eff(y, ut, rho, mu, 0.71) / y, 1e-12,
	                0);
}

static void test_opts(void **state)
{
	(void)state;
	fc_turb_opts o;
	fc_turb_opts_default(&o);
	FC_ASSERT_OK(fc_turb_check(&o));
	assert_int_equal(o.model, FC_TURB_SST);
	FC_ASSERT_CLOSE(o.intensity, 0.05, 0, 0);
	FC_ASSERT_CLOSE(o.prt, 0.85, 0, 0);
	o.intensity = -0.01;
	assert_int_equal(fc_turb_check(&o), FC_ERR_ARG);
	assert_non_null(strstr(fc_error_message(), "turb.intensity"));
	fc_turb_opts_default(&o);
	o.length = 0;
	assert_int_equal(fc_turb_check(&o), FC_ERR_ARG);
	assert_non_null(strstr(fc_error_message(), "turb.length"));
	fc_turb_opts_default(&o);
	o.prt = NAN;
	assert_int_equal(fc_turb_check(&o), FC_ERR_ARG);

	fc_params p;
	fc_params_default(&p);
	FC_ASSERT_OK(fc_turb_opts_from_params(&p, &o));
	assert_int_equal(o.model, FC_TURB_LAMINAR); /* the case-file default */
	FC_ASSERT_OK(fc_params_set(&p, "turb.model=sst"));
	FC_ASSERT_OK(fc_params_set(&p, "turb.wall=low-re"));
	FC_ASSERT_OK(fc_params_set(&p, "turb.intensity=0.02"));
	FC_ASSERT_OK(fc_turb_opts_from_params(&p, &o));
	assert_int_equal(o.model, FC_TURB_SST);
	assert_int_equal(o.wall, FC_TURB_WALL_LOWRE);
	FC_ASSERT_CLOSE(o.intensity, 0.02, 0, 0);
	assert_int_not_equal(fc_params_set(&p, "turb.length=0"), FC_OK);
	assert_non_null(strstr(fc_error_message(), "turb.length"));
	FC_ASSERT_OK(fc_params_set(&p, "turb.model=rng"));
	assert_int_equal(fc_turb_opts_from_params(&p, &o), FC_ERR_ARG);
	assert_non_null(strstr(fc_error_message(), "turb.model"));

	/* inlet values */
	FC_ASSERT_CLOSE(fc_turb_inlet_k(2.0, 0.05), 1.5 * 0.01, 1e-14, 0);
	FC_ASSERT_CLOSE(fc_turb_inlet_omega(0.015, 0.01),
	                sqrt(0.015) / (pow(0.09, 0.25) * 0.01), 1e-14, 0);
}

/* The grid and flow of the tests: n cells over len, air entering at U
 * along x at x = 0 and leaving at its end, a wall at y = 0, symmetry on
 * the other sides; `fo` for the caller's changes before the flow is
 * made (make_flow_u, make_flow_cross). */
static void channel_opts(fc_grid **g, const int n[3], const double len[3],
                         double U, fc_flow_opts *fo)
{
	fc_grid_opts go;
	fc_grid_opts_default(&go);
	for (int a = 0; a < 3; a++) {
		go.n[a] = n[a];
		go.len[a] = len[a];
	}
	FC_ASSERT_OK(fc_grid_create(&go, g));
	fc_flow_opts_default(fo);
	fo->rho = 1.2;
	fo->mu = 1.8e-5;
	for (int a = 0; a < 3; a++)
		for (int s = 0; s < 2; s++)
			fo->bc[a][s].type = FC_BC_SYMMETRY;
	fo->bc[0][0].type = FC_BC_INLET;
	fo->bc[0][0].vel[0] = U;
	fo->bc[0][1].type = FC_BC_OUTLET;
	fo->bc[1][0].type = FC_BC_WALL;
	fo->init[0] = U;
}

/* A small channel: wall at y-low, symmetry at y-high, inlet/outlet at
 * speed U. */
static void make_flow_u(fc_grid **g, fc_flow **f, double U)
{
	fc_flow_opts fo;
	channel_opts(g, (const int[3]){12, 8, 1},
	             (const double[3]){0.4, 0.1, 0.01}, U, &fo);
	fo.max_iter = 30;
	FC_ASSERT_OK(fc_flow_create(*g, &fo, f));
}

static void make_flow(fc_grid **g, fc_flow **f)
{
	make_flow_u(g, f, 2.0);
}

static void test_model(void **state)
{
	(void)state;
	fc_grid *g;
	fc_flow *f;
	make_flow(&g, &f);
	fc_turb_opts o;
	fc_turb_opts_default(&o);
	fc_turb *t = NULL;
	FC_ASSERT_OK(fc_turb_create(f, &o, NULL, &t));
	/* the wall distance of grid-aligned walls: the distance to y = 0 */
	const double *wd = fc_turb_wall_distance(t);
	for (int j = 0; j < g->n[1]; j++)
		FC_ASSERT_CLOSE(wd[FC_IDX(g, 3, j, 0)], g->xc[1][j], 1e-12, 0);
	/* inlet values everywhere at the start */
	FC_ASSERT_CLOSE(fc_turb_field(t, FC_TURB_K)[FC_IDX(g, 5, 5, 0)],
	                fc_turb_inlet_k(2.0, 0.05), 1e-12, 0);
	assert_null(fc_turb_field(t, 7));
	fc_flow_stats st;
	FC_ASSERT_OK(fc_flow_solve(f, &st));
	const double *k = fc_turb_field(t, FC_TURB_K);
	const double *w = fc_turb_field(t, FC_TURB_OMEGA);
	const double *mt = fc_turb_mut(t);
	const double *mu = fc_flow_get(f, FC_FLOW_MU);
	for (int j = 0; j < g->n[1]; j++)
		for (int i = 0; i < g->n[0]; i++) {
			size_t P = FC_IDX(g, i, j, 0);
			assert_true(k[P] > 0 && w[P] > 0 && mt[P] >= 0);
			FC_ASSERT_CLOSE(mu[P], 1.8e-5 + mt[P], 1e-12, 0);
		}
	double yp;
	double tau = fc_turb_side_shear(t, 1, 0, &yp);
	assert_true(tau > 0 && yp > 0);
	double res[2];
	fc_turb_residuals(t, res);
	assert_true(isfinite(res[0]) && isfinite(res[1]));
	fc_turb_destroy(&t);
	assert_null(t);
	fc_turb_destroy(&t); /* NULL is fine */
	fc_flow_destroy(&f);
	fc_grid_destroy(&g);
}

/* The gamma transition model: its key, bounded fields, and a laminar
 * entrance (Re_x 2000-4000 along the channel, the first cells at y+ ~ 7):
 * the intermittency next to the wall falls below the free stream's 1,
 * and the wall shear below the fully turbulent model's. */
static void test_transition(void **state)
{
	(void)state;
	fc_params p;
	fc_params_default(&p);
	fc_turb_opts o;
	FC_ASSERT_OK(fc_turb_opts_from_params(&p, &o));
	assert_int_equal(o.transition, FC_TURB_TRANS_NONE);
	FC_ASSERT_OK(fc_params_set(&p, "turb.transition=gamma"));
	FC_ASSERT_OK(fc_turb_opts_from_params(&p, &o));
	assert_int_equal(o.transition, FC_TURB_TRANS_GAMMA);
	FC_ASSERT_OK(fc_params_set(&p, "turb.transition=lm"));
	assert_int_equal(fc_turb_opts_from_params(&p, &o), FC_ERR_ARG);
	assert_non_null(strstr(fc_error_message(), "turb.transition"));
	fc_turb_opts_default(&o);
	o.transition = (fc_turb_transition)7;
	assert_int_equal(fc_turb_check(&o), FC_ERR_ARG);

	double tau[2];
	for (int q = 0; q < 2; q++) {
		fc_grid *g;
		fc_flow *f;
		make_flow_u(&g, &f, 0.15);
		fc_turb_opts_default(&o);
		o.intensity = 0.01;
		o.transition = q ? FC_TURB_TRANS_GAMMA : FC_TURB_TRANS_NONE;
		fc_turb *t = NULL;
		FC_ASSERT_OK(fc_turb_create(f, &o, NULL, &t));
		const double *gm = fc_turb_field(t, FC_TURB_GAMMA);
		if (!q) {
			assert_null(gm);
		} else {
			assert_non_null(gm);
			FC_ASSERT_CLOSE(gm[FC_IDX(g, 4, 4, 0)], 1.0, 0, 0);
		}
		fc_flow_stats st;
		FC_ASSERT_OK(fc_flow_solve(f, &st));
		const double *k = fc_turb_field(t, FC_TURB_K);
		for (int j = 0; j < g->n[1]; j++)
			for (int i = 0; i < g->n[0]; i++) {
				size_t P = FC_IDX(g, i, j, 0);
				assert_true(k[P] > 0);
				if (q)
					assert_true(gm[P] >= 0 && gm[P] <= 1);
			}
		if (q) {
			/* the first cells of the laminar entrance lose their
			 * intermittency; the top of the channel keeps it */
			assert_true(gm[FC_IDX(g, 6, 0, 0)] < 0.5);
			assert_true(gm[FC_IDX(g, 6, g->n[1] - 1, 0)] > 0.9);
		}
		double yp;
		tau[q] = fc_turb_side_shear(t, 1, 0, &yp);
		assert_true(tau[q] > 0);
		fc_turb_destroy(&t);
		fc_flow_destroy(&f);
		fc_grid_destroy(&g);
	}
	assert_true(tau[1] < tau[0]);
}

static void test_laminar_switch(void **state)
{
	(void)state;
	fc_grid *g;
	fc_flow *f;
	make_flow(&g, &f);
	fc_turb_opts o;
	fc_turb_opts_default(&o);
	o.model = FC_TURB_LAMINAR;
	fc_turb *t = NULL;
	FC_ASSERT_OK(fc_turb_create(f, &o, NULL, &t));
	fc_flow_stats st;
	FC_ASSERT_OK(fc_flow_solve(f, &st));
	const double *mu = fc_flow_get(f, FC_FLOW_MU);
	const double *mt = fc_turb_mut(t);
	for (int j = 0; j < g->n[1]; j++)
		for (int i = 0; i < g->n[0]; i++) {
			FC_ASSERT_CLOSE(mu[FC_IDX(g, i, j, 0)], 1.8e-5, 0, 0);
			FC_ASSERT_CLOSE(mt[FC_IDX(g, i, j, 0)], 0, 0, 0);
		}
	fc_turb_destroy(&t);
	fc_flow_destroy(&f);
	fc_grid_destroy(&g);
}

static void test_monitor_stats(void **state)
{
	(void)state;
	fc_grid *g;
	fc_flow *f;
	make_flow(&g, &f);
	fc_turb_opts o;
	fc_turb_opts_default(&o);
	o.avg_window = 10;
	fc_turb *t = NULL;
	FC_ASSERT_OK(fc_turb_create(f, &o, NULL, &t));
	double m, s;
	assert_int_equal(fc_turb_monitor_stats(t, 0, &m, &s), 0);
	fc_flow_stats st;
	FC_ASSERT_OK(fc_flow_solve(f, &st));
	assert_int_equal(fc_turb_monitor_stats(t, 0, &m, &s), 10);
	assert_true(isfinite(m) && s >= 0);
	fc_turb_destroy(&t);
	fc_flow_destroy(&f);
	fc_grid_destroy(&g);
}

/* A run resumed from a restart state continues the same iteration: the
 * state carries k, omega and mu_t with the flow, so 10 + 10 iterations
 * give the fields of 20; a state without them (an older file) still
 * resumes, from the inlet values. */
static void test_restart(void **state)
{
	(void)state;
	char path[700], old[700];
	const char *dir = fc_test_dir("turb");
	snprintf(path, sizeof path, "%s/restart.fcs", dir);
	snprintf(old, sizeof old, "%s/restart-flow-only.fcs", dir);
	fc_turb_opts o;
	fc_turb_opts_default(&o);
	fc_grid *ga, *gb;
	fc_flow *fa, *fb;
	fc_turb *ta = NULL, *tb = NULL;
	fc_flow_stats st;
	make_flow(&ga, &fa);
	FC_ASSERT_OK(fc_turb_create(fa, &o, NULL, &ta));
	fc_flow_iter it;
	for (int q = 0; q < 10; q++)
		FC_ASSERT_OK(fc_flow_iterate(fa, &it));
	FC_ASSERT_OK(fc_flow_write_state(fa, path));
	{
		/* the flow's own fields only, as an older version wrote them */
		fc_grid_state_field fl[5] = {
			{"u", FC_LOC_FACE_X, fc_flow_get(fa, FC_FLOW_U)},
			{"v", FC_LOC_FACE_Y, fc_flow_get(fa, FC_FLOW_V)},
			{"w", FC_LOC_FACE_Z, fc_flow_get(fa, FC_FLOW_W)},
			{"p", FC_LOC_CELL, fc_flow_get(fa, FC_FLOW_P)},
			{"mu", FC_LOC_CELL, fc_flow_get(fa, FC_FLOW_MU)},
		};
		FC_ASSERT_OK(fc_grid_state_write(ga, old, fl, 5, "iterations 10"));
	}
	for (int q = 0; q < 10; q++)
		FC_ASSERT_OK(fc_flow_iterate(fa, &it));

	make_flow(&gb, &fb);
	FC_ASSERT_OK(fc_turb_create(fb, &o, NULL, &tb));
	FC_ASSERT_OK(fc_flow_read_state(fb, path));
	assert_int_equal(fc_flow_iterations(fb), 10);
	for (int q = 0; q < 10; q++)
		FC_ASSERT_OK(fc_flow_iterate(fb, &it));
	const int var[] = {FC_FLOW_U, FC_FLOW_P, FC_FLOW_MU};
	for (size_t v = 0; v < sizeof var / sizeof var[0]; v++)
		FC_ASSERT_ARRAYS_CLOSE(fc_flow_get(fa, var[v]),
		                       fc_flow_get(fb, var[v]), ga->ntot, 0, 1e-15);
	for (int w = FC_TURB_K; w <= FC_TURB_OMEGA; w++)
		FC_ASSERT_ARRAYS_CLOSE(fc_turb_field(ta, w), fc_turb_field(tb, w),
		                       ga->ntot, 0, 1e-15);
	fc_turb_destroy(&tb);
	fc_flow_destroy(&fb);
	fc_grid_destroy(&gb);

	/* the older state: resumes with k and omega from the inlet */
	make_flow(&gb, &fb);
	FC_ASSERT_OK(fc_turb_create(fb, &o, NULL, &tb));
	FC_ASSERT_OK(fc_flow_read_state(fb, old));
	assert_int_equal(fc_flow_iterations(fb), 10);
	FC_ASSERT_CLOSE(fc_turb_field(tb, FC_TURB_K)[FC_IDX(gb, 5, 5, 0)],
	                fc_turb_inlet_k(2.0, 0.05), 1e-12, 0);
	FC_ASSERT_OK(fc_flow_solve(fb, &st));
	assert_true(st.iterations > 0 && st.iterations <= 20);
	/* a name is taken once */
	FC_ASSERT_FAILS(fc_flow_add_state(fb, "k", FC_LOC_CELL,
	                                  fc_flow_get(fb, FC_FLOW_P)),
	                FC_ERR_ARG, "already has a field k");
	FC_ASSERT_FAILS(fc_flow_add_state(fb, "p", FC_LOC_CELL,
	                                  fc_flow_get(fb, FC_FLOW_P)),
	                FC_ERR_ARG, "already has a field p");
	fc_turb_destroy(&tb);
	fc_flow_destroy(&fb);
	fc_grid_destroy(&gb);
	fc_turb_destroy(&ta);
	fc_flow_destroy(&fa);
	fc_grid_destroy(&ga);
}

/* The same on a flow across its walls' two tangential directions (an
 * inlet stream at an angle between walls at y = 0 and y = H), solved as
 * a study solves (fc_flow_solve, whose iterations update the model): the
 * flow's state hook sets the ghosts of k, omega and mu_t as the run it
 * resumes left them, the walls' other tangential speed from the velocity
 * read, and the residual's velocity scale is set from it too, so
 * that 10 + 10 iterations give the fields and residuals of 20 to the last
 * bit (before, the resumed run went on from inlet-valued ghosts and a
 * zero cross speed at its first iteration). The state is taken where the
 * pressure solver renews its set-up (flow.pressure_setup_every, 5):
 * between renewals the uninterrupted run's solver keeps the set-up of an
 * earlier matrix, which a state does not hold. (test_restart above
 * iterates without the model's updates, which fc_flow_solve makes.) */
static void make_flow_cross(fc_grid **g, fc_flow **f, int max_iter)
{
	fc_flow_opts fo;
	channel_opts(g, (const int[3]){10, 6, 4},
	             (const double[3]){0.3, 0.1, 0.08}, 2.0, &fo);
	fo.bc[0][0].vel[2] = 0.5;
	fo.bc[1][1].type = FC_BC_WALL;
	fo.init[2] = 0.5;
	fo.tol = 0;
	fo.max_iter = max_iter;
	FC_ASSERT_OK(fc_flow_create(*g, &fo, f));
}

/* a and b equal to the last bit on the unknowns of location loc (0-2
 * faces, 3 cells) */
static void assert_unknowns_equal(const fc_grid *g, int loc, const double *a,
                                  const double *b)
{
	int hi[3] = {g->n[0], g->n[1], g->n[2]};
	if (loc < 3)
		hi[loc]++;
	for (int k = 0; k < hi[2]; k++)
		for (int j = 0; j < hi[1]; j++)
			for (int i = 0; i < hi[0]; i++) {
				size_t P = FC_IDX(g, i, j, k);
				if (memcmp(&a[P], &b[P], sizeof a[P]) != 0)
					fail_msg("location %d, cell (%d, %d, %d): "
					         "%.17g and %.17g", loc, i, j, k,
					         a[P], b[P]);
			}
}

static void test_restart_cross(void **state)
{
	(void)state;
	char path[700];
	snprintf(path, sizeof path, "%s/restart-cross.fcs", fc_test_dir("turb"));
	fc_turb_opts o;
	fc_turb_opts_default(&o);
	fc_grid *ga, *gb, *gc;
	fc_flow *fa, *fb, *fc;
	fc_turb *ta = NULL, *tb = NULL, *tc = NULL;
	fc_flow_stats sa, sb, sc;
	/* a: 20 iterations at once; c: 10, its state read by b for 10 more */
	make_flow_cross(&ga, &fa, 20);
	FC_ASSERT_OK(fc_turb_create(fa, &o, NULL, &ta));
	FC_ASSERT_OK(fc_flow_solve(fa, &sa));
	make_flow_cross(&gc, &fc, 10);
	FC_ASSERT_OK(fc_turb_create(fc, &o, NULL, &tc));
	FC_ASSERT_OK(fc_flow_solve(fc, &sc));
	FC_ASSERT_OK(fc_flow_write_state(fc, path));
	make_flow_cross(&gb, &fb, 20);
	FC_ASSERT_OK(fc_turb_create(fb, &o, NULL, &tb));
	FC_ASSERT_OK(fc_flow_read_state(fb, path));
	FC_ASSERT_OK(fc_flow_solve(fb, &sb));
	assert_int_equal(sa.total_iter, 20);
	assert_int_equal(sb.total_iter, 20);
	/* the model has moved from its inlet values, the flow across the
	 * walls too */
	const double *k = fc_turb_field(ta, FC_TURB_K);
	assert_true(fabs(k[FC_IDX(ga, 5, 0, 2)] / k[FC_IDX(ga, 5, 3, 2)] - 1) > 1e-2);
	const double *w = fc_flow_get(fa, FC_FLOW_W);
	assert_true(fabs(w[FC_IDX(ga, 5, 0, 2)] - 0.5) > 1e-3);
	const int var[] = {FC_FLOW_U, FC_FLOW_V, FC_FLOW_W, FC_FLOW_P, FC_FLOW_MU};
	const int loc[] = {0, 1, 2, 3, 3};
	for (size_t v = 0; v < sizeof var / sizeof var[0]; v++)
		assert_unknowns_equal(ga, loc[v], fc_flow_get(fa, var[v]),
		                      fc_flow_get(fb, var[v]));
	for (int q = FC_TURB_K; q <= FC_TURB_OMEGA; q++)
		assert_unknowns_equal(ga, 3, fc_turb_field(ta, q),
		                      fc_turb_field(tb, q));
	/* and so do the residuals it reports */
	assert_memory_equal(sa.res, sb.res, sizeof sa.res);
	/* a run resumed with no iteration left to do (here: at its cap) has
	 * the wall laws of the run it resumes, for what it computes next
	 * (the heat links read them) */
	fc_grid *gd;
	fc_flow *fd;
	fc_turb *td = NULL;
	fc_flow_stats sd;
	make_flow_cross(&gd, &fd, 10);
	FC_ASSERT_OK(fc_turb_create(fd, &o, NULL, &td));
	FC_ASSERT_OK(fc_flow_read_state(fd, path));
	FC_ASSERT_OK(fc_flow_solve(fd, &sd));
	assert_int_equal(sd.iterations, 0);
	double ypc, ypd;
	double tauc = fc_turb_side_shear(tc, 1, 0, &ypc);
	double taud = fc_turb_side_shear(td, 1, 0, &ypd);
	assert_true(tauc > 0 && ypc > 0);
	assert_memory_equal(&taud, &tauc, sizeof tauc);
	assert_memory_equal(&ypd, &ypc, sizeof ypc);
	fc_turb_destroy(&td);
	fc_flow_destroy(&fd);
	fc_grid_destroy(&gd);
	fc_turb_destroy(&tb);
	fc_flow_destroy(&fb);
	fc_grid_destroy(&gb);
	fc_turb_destroy(&tc);
	fc_flow_destroy(&fc);
	fc_grid_destroy(&gc);
	fc_turb_destroy(&ta);
	fc_flow_destroy(&fa);
	fc_grid_destroy(&ga);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_tplus_kader),
		cmocka_unit_test(test_uplus),
		cmocka_unit_test(test_utau),
		cmocka_unit_test(test_opts),
		cmocka_unit_test(test_model),
		cmocka_unit_test(test_transition),
		cmocka_unit_test(test_laminar_switch),
		cmocka_unit_test(test_monitor_stats),
		cmocka_unit_test(test_restart),
		cmocka_unit_test(test_restart_cross),
	};
	int rc = cmocka_run_group_tests(tests, NULL, NULL);
	fc_grid_mpi_finalize();
	return rc;
}
