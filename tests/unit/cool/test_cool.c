/* cool: sphere reference, options, time accuracy, outputs, error paths. */
#include "fc_test.h"

#include <math.h>
#include <string.h>

#include "fruitcool/cool.h"
#include "fruitcool/shape.h"
#ifdef FC_HAVE_OPENMP
#include <omp.h>
#endif

static void test_roots_series(void **state)
{
	(void)state;
	double l[3];
	/* Bi = 1: cot l = 0, l = pi/2, 3 pi/2, ... */
	fc_cool_sphere_roots(1.0, 3, l);
	FC_ASSERT_CLOSE(l[0], FC_PI / 2, 1e-12, 0);
	FC_ASSERT_CLOSE(l[2], 5 * FC_PI / 2, 1e-12, 0);
	/* before any cooling reaches it, the centre is at the initial value */
	double tc, tm;
	fc_cool_sphere_series(5.0, 1e-3, 0, 300, &tc, &tm);
	FC_ASSERT_CLOSE(tc, 1.0, 0, 1e-6);
	/* lumped limit: theta = exp(-3 Bi Fo) */
	fc_cool_sphere_series(1e-3, 200, 0.5, 50, &tc, &tm);
	FC_ASSERT_CLOSE(tm, exp(-3 * 1e-3 * 200), 1e-3, 0);
	FC_ASSERT_CLOSE(tc, tm, 1e-3, 0);
	/* the time inverts the series */
	double R = 0.04, a = 1.4e-7;
	double t = fc_cool_sphere_time(2.0, R, a, 0, 0.125);
	fc_cool_sphere_series(2.0, t * a / (R * R), 0, 300, &tc, NULL);
	FC_ASSERT_CLOSE(tc, 0.125, 1e-9, 0);
	/* saturation pressure: 610.94 Pa at 0 degC, 2339 Pa at 20 degC */
	FC_ASSERT_CLOSE(fc_cool_psat(0), 610.94, 1e-12, 0);
	FC_ASSERT_CLOSE(fc_cool_psat(20), 2339, 5e-3, 0);
}

static fc_cool_fruit sphere_fruit(double R, double h, double x, int id)
{
	fc_cool_fruit f;
	fc_cool_fruit_init(&f);
	f.volume = 4.0 / 3.0 * FC_PI * R * R * R;
	f.area = 4 * FC_PI * R * R;
	f.h_mean = h;
	f.centre = fc_v3(x, 0, 0);
	f.id = id;
	return f;
}

static void plain_opts(fc_cool_opts *o)
{
	fc_cool_opts_default(o);
	o->respiration = 0;
	o->evaporation = 0;
	o->progress = 0;
}

/* BDF2 with the step set by dtheta: halving dtheta halves the steps, and
 * the error of t_78 (against a run with 16x smaller steps) drops ~4x. */
static void test_time_order(void **state)
{
	(void)state;
	fc_cool_fruit f = sphere_fruit(0.04, 30, 0, 1);
	double t[3], dth[3] = {0.04, 0.02, 0.0025};
	for (int i = 0; i < 3; i++) {
		fc_cool_opts o;
		plain_opts(&o);
		o.dtheta = dth[i];
		o.dt_max = 1e5;
		o.dt_initial = 1;
		fc_cool_result *r;
		assert_int_equal(fc_cool_run(&o, 1, &f, &r), FC_OK);
		t[i] = r->fruit[0].t_78_core;
		fc_cool_result_destroy(&r);
		assert_null(r);
	}
	double e1 = fabs(t[0] - t[2]), e2 = fabs(t[1] - t[2]);
	assert_true(e1 > 0 && e2 > 0);
	double order = log(e1 / e2) / log(2.0);
	assert_true(order > 1.5);
}

static void test_box_and_outputs(void **state)
{
	(void)state;
	fc_cool_fruit f[3] = {sphere_fruit(0.035, 40, 0, 1),
	                      sphere_fruit(0.04, 15, 0.1, 2),
	                      sphere_fruit(0.038, 25, 0.2, 3)};
	fc_cool_opts o;
	plain_opts(&o);
	o.history_every = 5;
	fc_cool_result *r;
	assert_int_equal(fc_cool_run(&o, 3, f, &r), FC_OK);
	assert_int_equal(r->n, 3);
	assert_true(r->reached);
	assert_int_equal(r->slowest, 1); /* the largest fruit with the lowest h */
	double m = 0, s2 = 0;
	for (int i = 0; i < 3; i++)
		m += r->fruit[i].t_78 / 3;
	for (int i = 0; i < 3; i++)
		s2 += (r->fruit[i].t_78 - m) * (r->fruit[i].t_78 - m) / 2;
	FC_ASSERT_CLOSE(r->t78_mean, m, 1e-12, 0);
	FC_ASSERT_CLOSE(r->t78_cv, sqrt(s2) / m, 1e-9, 0);
	FC_ASSERT_CLOSE(r->t78_max, r->fruit[1].t_78, 0, 0);
	for (int i = 0; i < 3; i++) {
		/* the half time comes first, the centre lags the mean */
		assert_true(r->fruit[i].t_half < r->fruit[i].t_78);
		assert_true(r->fruit[i].t_78_mean < r->fruit[i].t_78_core);
		FC_ASSERT_CLOSE(r->fruit[i].t_78, r->fruit[i].t_78_core, 0, 0);
		assert_true(r->fruit[i].balance_error < 1e-2);
	}
	/* the last history point is the end state */
	FC_ASSERT_CLOSE(r->time[r->nt - 1], r->t_end, 1e-12, 0);
	FC_ASSERT_CLOSE(r->t_core[(size_t)1 * r->nt + r->nt - 1],
	                r->fruit[1].t_core_end, 1e-12, 0);
	char dir[512], path[600];
	snprintf(dir, sizeof dir, "%s/cool-out", FC_TEST_TMP);
	assert_int_equal(fc_cool_write_csv(r, dir), FC_OK);
	snprintf(path, sizeof path, "%s/cooling_fruit.csv", dir);
	char *txt;
	size_t len;
	assert_int_equal(fc_file_read_all(path, &txt, &len), FC_OK);
	int lines = 0;
	for (size_t i = 0; i < len; i++)
		lines += txt[i] == '\n';
	assert_int_equal(lines, 4);
	assert_non_null(strstr(txt, "t_78_s"));
	fc_free(txt);
	snprintf(path, sizeof path, "%s/cooling_history.csv", dir);
	assert_true(fc_path_exists(path));
#ifdef FC_HAVE_PLPLOT
	assert_int_equal(fc_cool_figures(r, dir), FC_OK);
	snprintf(path, sizeof path, "%s/cooling_times.png", dir);
	assert_true(fc_path_exists(path));
	snprintf(path, sizeof path, "%s/cooling_histories.svg", dir);
	assert_true(fc_path_exists(path));
#endif
	char buf[1024];
	fc_cool_summary(r, buf, sizeof buf);
	assert_non_null(strstr(buf, "Seven-eighths"));
	fc_cool_result_destroy(&r);
}

/* Air balance: of two equal fruit, the downstream one sees warmer air and
 * cools more slowly; evaporation makes the fruit lose water. */
static void test_air_balance_evaporation(void **state)
{
	(void)state;
	fc_cool_fruit f[2] = {sphere_fruit(0.04, 20, 0, 1),
	                      sphere_fruit(0.04, 20, 0.3, 2)};
	f[0].hm_mean = f[1].hm_mean = 20 / (1.292 * 1006.0);
	fc_cool_opts o;
	fc_cool_opts_default(&o);
	o.progress = 0;
	o.air = FC_COOL_AIR_BALANCE;
	o.air_mass_flow = 0.002;
	o.air_layers = 2;
	fc_cool_result *r;
	assert_int_equal(fc_cool_run(&o, 2, f, &r), FC_OK);
	assert_true(r->fruit[1].t_78 > r->fruit[0].t_78);
	assert_true(r->fruit[0].moisture_loss > 0);
	assert_true(r->balance_error_max < 1e-2);
	fc_cool_result_destroy(&r);
	/* the inlet model: both the same */
	o.air = FC_COOL_AIR_INLET;
	assert_int_equal(fc_cool_run(&o, 2, f, &r), FC_OK);
	FC_ASSERT_CLOSE(r->fruit[1].t_78, r->fruit[0].t_78, 1e-12, 0);
	fc_cool_result_destroy(&r);
}

static void test_params_and_errors(void **state)
{
	(void)state;
	fc_params p;
	fc_params_default(&p);
	fc_cool_opts o, d;
	assert_int_equal(fc_cool_opts_from_params(&p, &o), FC_OK);
	fc_cool_opts_default(&d);
	FC_ASSERT_CLOSE(o.k, d.k, 0, 0);
	FC_ASSERT_CLOSE(o.cp, d.cp, 0, 0);
	FC_ASSERT_CLOSE(o.rho, d.rho, 0, 0);
	assert_int_equal(o.model, FC_COOL_RADIAL);
	assert_int_equal(fc_params_set(&p, "cooling.model=voxel"), FC_OK);
	assert_int_equal(fc_cool_opts_from_params(&p, &o), FC_OK);
	assert_int_equal(o.model, FC_COOL_VOXEL);
	assert_int_equal(fc_params_set(&p, "cooling.model=cubes"), FC_OK);
	assert_int_equal(fc_cool_opts_from_params(&p, &o), FC_ERR_ARG);
	fc_error_clear();
	/* the voxel model needs a mesh */
	fc_cool_fruit f = sphere_fruit(0.04, 20, 0, 1);
	fc_cool_result *r = NULL;
	plain_opts(&o);
	o.model = FC_COOL_VOXEL;
	assert_int_equal(fc_cool_run(&o, 1, &f, &r), FC_ERR_ARG);
	assert_null(r);
	/* no temperature difference */
	plain_opts(&o);
	o.t_air = o.t_initial;
	assert_int_equal(fc_cool_run(&o, 1, &f, &r), FC_ERR_ARG);
	/* no h */
	plain_opts(&o);
	f.h_mean = 0;
	assert_int_equal(fc_cool_run(&o, 1, &f, &r), FC_ERR_ARG);
	fc_error_clear();
}

/* The coupling callback: called before every step with the surface; an h
 * it writes is used (a callback doubling h from the start cools as a run
 * with twice the h), and its error stops the run. */
typedef struct cb_state {
	int calls;
	double factor, last_t;
	fc_status fail_at; /* FC_OK: never; otherwise fail on the 3rd call */
} cb_state;

static fc_status cb_scale(void *user, double t, int n,
                          const fc_cool_surface *s)
{
	cb_state *c = user;
	assert_int_equal(n, 1);
	assert_true(t >= c->last_t);
	c->last_t = t;
	if (++c->calls == 3 && c->fail_at != FC_OK)
		return FC_FAIL(c->fail_at, "coupling failed");
	assert_int_equal(s[0].ns, 1);
	assert_true(s[0].ts[0] <= 20 + 1e-9);
	if (c->calls == 1)
		s[0].h[0] *= c->factor;
	return FC_OK;
}

static void test_surface_callback(void **state)
{
	(void)state;
	fc_cool_fruit f1 = sphere_fruit(0.04, 15, 0, 1);
	fc_cool_fruit f2 = sphere_fruit(0.04, 30, 0, 1);
	fc_cool_opts o;
	plain_opts(&o);
	fc_cool_result *r1, *r2;
	cb_state c = {0, 2.0, 0, FC_OK};
	o.surface_fn = cb_scale;
	o.surface_user = &c;
	assert_int_equal(fc_cool_run(&o, 1, &f1, &r1), FC_OK);
	assert_int_equal(c.calls, r1->steps + 1); /* and once at the end */
	plain_opts(&o);
	assert_int_equal(fc_cool_run(&o, 1, &f2, &r2), FC_OK);
	FC_ASSERT_CLOSE(r1->fruit[0].t_78_core, r2->fruit[0].t_78_core, 1e-9, 0);
	assert_true(r1->balance_error_total < 1e-3);
	fc_cool_result_destroy(&r1);
	fc_cool_result_destroy(&r2);
	c = (cb_state){0, 1.0, 0, FC_ERR_DIVERGED};
	o.surface_fn = cb_scale;
	o.surface_user = &c;
	assert_int_equal(fc_cool_run(&o, 1, &f1, &r1), FC_ERR_DIVERGED);
	assert_null(r1);
	fc_error_clear();
}

/* A failing allocation anywhere in a voxel run is reported, not leaked. */
static void test_alloc_failure(void **state)
{
	(void)state;
	fc_mesh *m;
	assert_int_equal(fc_shape_mesh_sphere(0.04, 2, &m), FC_OK);
	fc_cool_fruit f;
	fc_cool_fruit_init(&f);
	f.mesh = m;
	f.ntri = m->nt;
	f.h_mean = 20;
	fc_cool_opts o;
	plain_opts(&o);
	o.model = FC_COOL_VOXEL;
	o.voxel_n = 8;
	int failed = 0;
	for (long k = 1; k < 40; k++) {
		fc_cool_result *r = NULL;
		fc_alloc_fail_after(k);
		fc_status s = fc_cool_run(&o, 1, &f, &r);
		fc_alloc_fail_after(0);
		if (s != FC_OK) {
			assert_int_equal(s, FC_ERR_NOMEM);
			assert_null(r);
			failed++;
		}
		fc_cool_result_destroy(&r);
		fc_error_clear();
	}
	assert_true(failed > 10);
	fc_mesh_destroy(&m);
}

/* Voxel fruit on 1 and 2 threads: the same numbers, bit for bit. */
static void test_threads(void **state)
{
	(void)state;
#ifdef FC_HAVE_OPENMP
	fc_mesh *m[3];
	fc_cool_fruit f[3];
	for (int i = 0; i < 3; i++) {
		assert_int_equal(fc_shape_mesh_sphere(0.03 + 0.005 * i, 2, &m[i]),
		                 FC_OK);
		fc_cool_fruit_init(&f[i]);
		f[i].mesh = m[i];
		f[i].ntri = m[i]->nt;
		f[i].h_mean = 15 + 10 * i;
		f[i].hm_mean = 0.01;
	}
	fc_cool_opts o;
	fc_cool_opts_default(&o);
	o.progress = 0;
	o.model = FC_COOL_VOXEL;
	o.voxel_n = 10;
	fc_cool_result *r[2];
	for (int k = 0; k < 2; k++) {
		omp_set_num_threads(k + 1);
		assert_int_equal(fc_cool_run(&o, 3, f, &r[k]), FC_OK);
	}
	assert_int_equal(r[0]->steps, r[1]->steps);
	for (int i = 0; i < 3; i++) {
		assert_memory_equal(&r[0]->fruit[i].t_78, &r[1]->fruit[i].t_78,
		                    sizeof(double));
		assert_memory_equal(&r[0]->fruit[i].moisture_loss,
		                    &r[1]->fruit[i].moisture_loss, sizeof(double));
	}
	for (int k = 0; k < 2; k++)
		fc_cool_result_destroy(&r[k]);
	for (int i = 0; i < 3; i++)
		fc_mesh_destroy(&m[i]);
#endif
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_roots_series),
		cmocka_unit_test(test_time_order),
		cmocka_unit_test(test_box_and_outputs),
		cmocka_unit_test(test_air_balance_evaporation),
		cmocka_unit_test(test_params_and_errors),
		cmocka_unit_test(test_surface_callback),
		cmocka_unit_test(test_alloc_failure),
		cmocka_unit_test(test_threads),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
