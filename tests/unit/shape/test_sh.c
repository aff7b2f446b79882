/* Spherical harmonics, quadrature, icosphere, SH shapes and fitting. */
#include "fc_test.h"

#include <string.h>

#include "shape/shape_impl.h"

typedef struct pair {
	int degree, i, j;
} pair;

static double prod_fn(void *user, fc_vec3 u)
{
	const pair *p = user;
	double y[121];
	fc_sh_basis(p->degree, u, y);
	return y[p->i] * y[p->j];
}

static void test_sh_orthonormal(void **state)
{
	(void)state;
	const int L = 6, n = fc_sh_count(L);
	for (int i = 0; i < n; i++)
		for (int j = 0; j <= i; j++) {
			pair p = {L, i, j};
			double v = fc_sphere_quadrature(2 * L + 2, 4 * L + 4,
			                                prod_fn, &p);
			FC_ASSERT_CLOSE(v, i == j ? 1.0 : 0.0, 0, 1e-12);
		}
}

static void test_sh_known_values(void **state)
{
	(void)state;
	double y[9];
	/* Y_00 = 1/sqrt(4 pi); Y_10 = sqrt(3/(4 pi)) z; Y_20 at the pole */
	fc_sh_basis(2, fc_v3(0, 0, 1), y);
	FC_ASSERT_CLOSE(y[0], 1 / sqrt(4 * FC_PI), 1e-14, 0);
	FC_ASSERT_CLOSE(y[fc_sh_index(1, 0)], sqrt(3 / (4 * FC_PI)), 1e-14, 0);
	FC_ASSERT_CLOSE(y[fc_sh_index(2, 0)], sqrt(5 / (4 * FC_PI)), 1e-14, 0);
	FC_ASSERT_CLOSE(y[fc_sh_index(1, 1)], 0, 0, 1e-15);
	fc_sh_basis(2, fc_v3(1, 0, 0), y);
	FC_ASSERT_CLOSE(y[fc_sh_index(1, 1)], sqrt(3 / (4 * FC_PI)), 1e-14, 0);
	FC_ASSERT_CLOSE(y[fc_sh_index(1, -1)], 0, 0, 1e-15);
}

static void test_sh_fit_exact(void **state)
{
	(void)state;
	const int L = 8, nc = fc_sh_count(L), n = 400;
	fc_vec3 dirs[400];
	double r[400], c[81], got[81], y[81];
	fc_sphere_fibonacci(n, dirs);
	fc_rng g;
	fc_rng_init(&g, 3, 0);
	for (int j = 0; j < nc; j++)
		c[j] = fc_rng_normal(&g);
	for (int i = 0; i < n; i++) {
		fc_sh_basis(L, dirs[i], y);
		r[i] = 0;
		for (int j = 0; j < nc; j++)
			r[i] += c[j] * y[j];
	}
	FC_ASSERT_OK(fc_sh_fit(L, dirs, n, r, 1, got));
	for (int j = 0; j < nc; j++)
		FC_ASSERT_CLOSE(got[j], c[j], 0, 1e-10);
	FC_ASSERT_FAILS(fc_sh_fit(L, dirs, 50, r, 1, got), FC_ERR_ARG,
	                "cannot determine");
}

static void test_fibonacci_unit(void **state)
{
	(void)state;
	fc_vec3 d[1000];
	fc_sphere_fibonacci(1000, d);
	fc_vec3 s = fc_v3(0, 0, 0);
	for (int i = 0; i < 1000; i++) {
		FC_ASSERT_CLOSE(fc_v3_norm(d[i]), 1.0, 1e-14, 0);
		s = fc_v3_add(s, d[i]);
	}
	FC_ASSERT_CLOSE(fc_v3_norm(s) / 1000, 0, 0, 1e-3);
}

static void test_icosphere(void **state)
{
	(void)state;
	for (int level = 0; level <= 4; level++) {
		fc_mesh *m;
		FC_ASSERT_OK(fc_icosphere(level, &m));
		assert_int_equal(m->nv, 10 * (1 << (2 * level)) + 2);
		assert_int_equal(m->nt, 20 * (1 << (2 * level)));
		fc_mesh_topology t;
		FC_ASSERT_OK(fc_mesh_check(m, &t));
		assert_true(t.closed && t.manifold && t.oriented && t.outward);
		assert_int_equal(t.euler, 2);
		fc_mesh_destroy(&m);
	}
	fc_mesh *m = NULL;
	FC_ASSERT_FAILS(fc_icosphere(12, &m), FC_ERR_ARG, "level");
}

static void test_sphere_shape(void **state)
{
	(void)state;
	fc_shape *s;
	FC_ASSERT_OK(fc_shape_create(4, &s));
	const double R = 0.04;
	s->coef[0] = R * sqrt(4 * FC_PI);
	FC_ASSERT_CLOSE(fc_shape_radius(s, fc_v3(0.6, 0, 0.8)), R, 1e-14, 0);
	FC_ASSERT_CLOSE(fc_shape_volume(s), 4.0 / 3 * FC_PI * R * R * R, 1e-13,
	                0);
	double lo, hi;
	fc_shape_radius_range(s, &lo, &hi);
	FC_ASSERT_CLOSE(lo, R, 1e-13, 0);
	FC_ASSERT_CLOSE(hi, R, 1e-13, 0);
	fc_mesh *m;
	FC_ASSERT_OK(fc_shape_mesh(s, 3, &m));
	fc_shape_metrics mt;
	FC_ASSERT_OK(fc_shape_metrics_of_mesh(m, 1000, &mt));
	FC_ASSERT_CLOSE(mt.height, 2 * R, 1e-12, 0);
	FC_ASSERT_CLOSE(mt.width, 2 * R, 2e-3, 0);
	FC_ASSERT_CLOSE(mt.r_min, R, 1e-12, 0);
	fc_mesh_destroy(&m);
	/* a negative radius cannot be meshed */
	s->coef[fc_sh_index(1, 0)] = 2 * s->coef[0];
	FC_ASSERT_FAILS(fc_shape_mesh(s, 2, &m), FC_ERR_ARG, "<= 0");
	assert_null(m);
	fc_shape_destroy(&s);
	assert_null(s);
}

/* A smooth SH body with known coefficients, about its origin. */
static fc_shape *known_body(void)
{
	fc_shape *s;
	if (fc_shape_create(6, &s) != FC_OK)
		return NULL;
	s->coef[0] = 0.038 * sqrt(4 * FC_PI);
	s->coef[fc_sh_index(2, 0)] = -0.004;
	s->coef[fc_sh_index(2, 2)] = 0.002;
	s->coef[fc_sh_index(3, -1)] = 0.0015;
	s->coef[fc_sh_index(4, 3)] = -0.001;
	s->coef[fc_sh_index(5, 0)] = 0.0008;
	s->coef[fc_sh_index(6, -5)] = 0.0006;
	return s;
}

static void test_fit_known_body(void **state)
{
	(void)state;
	fc_shape *s = known_body(), *f = NULL;
	assert_non_null(s);
	fc_mesh *m;
	FC_ASSERT_OK(fc_shape_mesh(s, 6, &m));
	fc_shape_fit_opts o = fc_shape_fit_opts_default();
	o.orient = FC_ORIENT_NONE;
	o.keep_origin = 1;
	o.degree = 10;
	fc_shape_fit_stats st;
	FC_ASSERT_OK(fc_shape_fit_mesh(m, &o, "body", &f, &st));
	double lo, hi;
	fc_shape_radius_range(s, &lo, &hi);
	fc_vec3 d[2000];
	fc_sphere_fibonacci(2000, d);
	double emax = 0;
	for (int i = 0; i < 2000; i++) {
		fc_vec3 u = fc_quat_rotate(fc_quat_from_axis_angle(fc_v3(1, 2, 3),
		                                                   0.3),
		                           d[i]);
		emax = fmax(emax, fabs(fc_shape_radius(f, u) -
		                       fc_shape_radius(s, u)));
	}
	assert_true(emax < 0.005 * hi);
	FC_ASSERT_CLOSE(fc_shape_volume(f), fc_shape_volume(s), 1e-3, 0);
	assert_true(st.max_error < 0.005 * st.r_max);
	fc_shape_destroy(&f);
	fc_shape_destroy(&s);
	fc_mesh_destroy(&m);
}

static void test_frame_principal(void **state)
{
	(void)state;
	/* An oblate ellipsoid, rotated: its short axis (largest moment) is
	 * found as z, up to sign. */
	fc_mesh *m;
	FC_ASSERT_OK(fc_icosphere(4, &m));
	fc_quat q = fc_quat_from_axis_angle(fc_v3(0.3, -0.5, 0.8), 1.1);
	for (int i = 0; i < m->nv; i++) {
		fc_vec3 v = m->v[i];
		v = fc_v3(0.045 * v.x, 0.040 * v.y, 0.032 * v.z);
		m->v[i] = fc_v3_add(fc_quat_rotate(q, v), fc_v3(0.1, 0.2, 0.3));
	}
	fc_shape_fit_opts o = fc_shape_fit_opts_default();
	fc_vec3 c;
	fc_mat3 f;
	FC_ASSERT_OK(fc_shape_frame(m, &o, &c, &f));
	FC_ASSERT_CLOSE(c.x, 0.1, 0, 1e-9);
	fc_vec3 z = fc_v3(f.m[0][2], f.m[1][2], f.m[2][2]);
	fc_vec3 x = fc_v3(f.m[0][0], f.m[1][0], f.m[2][0]);
	FC_ASSERT_CLOSE(fabs(fc_v3_dot(z, fc_quat_rotate(q, fc_v3(0, 0, 1)))), 1,
	                1e-9, 0);
	FC_ASSERT_CLOSE(fabs(fc_v3_dot(x, fc_quat_rotate(q, fc_v3(1, 0, 0)))), 1,
	                1e-9, 0);
	FC_ASSERT_CLOSE(fc_m3_det(&f), 1, 1e-12, 0);
	fc_mesh_destroy(&m);
}

/* Torus: closed and manifold, but not star-shaped about its centroid. */
static fc_mesh *torus(void)
{
	const int nu = 24, nv = 12;
	fc_mesh *m;
	if (fc_mesh_create(nu * nv, 2 * nu * nv, &m) != FC_OK)
		return NULL;
	for (int i = 0; i < nu; i++)
		for (int j = 0; j < nv; j++) {
			double a = 2 * FC_PI * i / nu, b = 2 * FC_PI * j / nv;
			double R = 0.04 + 0.015 * cos(b);
			fc_mesh_add_vertex(m, fc_v3(R * cos(a), R * sin(a),
			                            0.015 * sin(b)),
			                   NULL);
		}
	for (int i = 0; i < nu; i++)
		for (int j = 0; j < nv; j++) {
			int a = i * nv + j, b = ((i + 1) % nu) * nv + j;
			int c = ((i + 1) % nu) * nv + (j + 1) % nv,
			    d = i * nv + (j + 1) % nv;
			fc_mesh_add_triangle(m, a, b, c);
			fc_mesh_add_triangle(m, a, c, d);
		}
	return m;
}

static void test_fit_rejects(void **state)
{
	(void)state;
	fc_shape_fit_opts o = fc_shape_fit_opts_default();
	o.degree = 4;
	fc_shape *f = NULL;
	fc_mesh *t = torus();
	assert_non_null(t);
	fc_mesh_topology top;
	FC_ASSERT_OK(fc_mesh_check(t, &top));
	assert_true(top.closed && top.outward);
	/* the centroid lies in the hole: the rays in the equatorial plane
	 * cross the ring twice, the others miss it */
	FC_ASSERT_FAILS(fc_shape_fit_mesh(t, &o, "torus.stl", &f, NULL),
	                FC_ERR_ARG, "torus.stl");
	assert_null(f);
	fc_mesh_destroy(&t);
	/* an open mesh */
	fc_mesh *m;
	FC_ASSERT_OK(fc_icosphere(3, &m));
	m->nt--;
	FC_ASSERT_FAILS(fc_shape_fit_mesh(m, &o, "open.stl", &f, NULL),
	                FC_ERR_ARG, "open.stl");
	fc_mesh_destroy(&m);
}

static void test_signature_star(void **state)
{
	(void)state;
	fc_mesh *t = torus();
	fc_vec3 d[3] = {{1, 0, 0}, {0, 1, 0}, {-1, 0, 0}};
	double r[3];
	/* from a point inside the ring, the ray along -x leaves it, crosses
	 * the hole, enters and leaves again */
	FC_ASSERT_FAILS(fc_shape_signature(t, fc_v3(0.04, 0, 0), d, 3, r, "t"),
	                FC_ERR_ARG, "star-shaped");
	fc_mesh_destroy(&t);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_sh_orthonormal),
		cmocka_unit_test(test_sh_known_values),
		cmocka_unit_test(test_sh_fit_exact),
		cmocka_unit_test(test_fibonacci_unit),
		cmocka_unit_test(test_icosphere),
		cmocka_unit_test(test_sphere_shape),
		cmocka_unit_test(test_fit_known_body),
		cmocka_unit_test(test_frame_principal),
		cmocka_unit_test(test_fit_rejects),
		cmocka_unit_test(test_signature_star),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
