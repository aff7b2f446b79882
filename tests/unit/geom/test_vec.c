/* Matrices, the symmetric eigen-solver and quaternions. */
#include "fc_test.h"

#include <string.h>

static void assert_vec_close(fc_vec3 a, fc_vec3 b, double tol)
{
	FC_ASSERT_CLOSE(a.x, b.x, 0, tol);
	FC_ASSERT_CLOSE(a.y, b.y, 0, tol);
	FC_ASSERT_CLOSE(a.z, b.z, 0, tol);
}

static void assert_mat_close(const fc_mat3 *a, const fc_mat3 *b, double tol)
{
	for (int i = 0; i < 3; i++)
		for (int j = 0; j < 3; j++)
			FC_ASSERT_CLOSE(a->m[i][j], b->m[i][j], 0, tol);
}

/* R R^T = 1 and det R = +1. */
static void assert_rotation(const fc_mat3 *r, double tol)
{
	fc_mat3 rt = fc_m3_transpose(r), p = fc_m3_mul(r, &rt);
	fc_mat3 id = fc_m3_identity();
	assert_mat_close(&p, &id, tol);
	FC_ASSERT_CLOSE(fc_m3_det(r), 1.0, 0, tol);
}

static fc_quat random_quat(fc_rng *g)
{
	double u1 = fc_rng_uniform(g), u2 = fc_rng_uniform(g);
	return fc_quat_random(u1, u2, fc_rng_uniform(g));
}

static void test_matrix_basics(void **state)
{
	(void)state;
	fc_mat3 a = {{{1, 2, 3}, {0, 1, 4}, {5, 6, 0}}};
	FC_ASSERT_CLOSE(fc_m3_det(&a), 1.0, 0, 1e-14);
	/* The inverse of a, known in closed form. */
	fc_mat3 inv = {{{-24, 18, 5}, {20, -15, -4}, {-5, 4, 1}}};
	fc_mat3 p = fc_m3_mul(&a, &inv), id = fc_m3_identity();
	assert_mat_close(&p, &id, 1e-14);
	fc_mat3 t = fc_m3_transpose(&a);
	FC_ASSERT_CLOSE(t.m[0][2], 5.0, 0, 0);
	FC_ASSERT_CLOSE(t.m[2][0], 3.0, 0, 0);
	fc_vec3 v = fc_v3(1, -2, 0.5);
	assert_vec_close(fc_m3_tmul_v(&a, v), fc_m3_mul_v(&t, v), 1e-15);
}

static void test_axis_angle(void **state)
{
	(void)state;
	fc_quat q = fc_quat_from_axis_angle(fc_v3(0, 0, 1), FC_PI / 2);
	assert_vec_close(fc_quat_rotate(q, fc_v3(1, 0, 0)), fc_v3(0, 1, 0),
	                 1e-15);
	assert_vec_close(fc_quat_rotate(q, fc_v3(0, 0, 2)), fc_v3(0, 0, 2),
	                 1e-15);
	/* A long axis is normalised. */
	fc_quat q2 = fc_quat_from_axis_angle(fc_v3(0, 0, 7), FC_PI / 2);
	FC_ASSERT_CLOSE(q2.w, q.w, 0, 1e-15);
	FC_ASSERT_CLOSE(q2.z, q.z, 0, 1e-15);
	fc_quat n = fc_quat_normalize((fc_quat){2, 0, 0, 0});
	FC_ASSERT_CLOSE(n.w, 1.0, 0, 0);
	n = fc_quat_normalize((fc_quat){0, 0, 0, 0});
	FC_ASSERT_CLOSE(n.w, 1.0, 0, 0);
}

static void test_rotate_identities(void **state)
{
	(void)state;
	fc_rng g;
	fc_rng_init(&g, 7, 1);
	for (int it = 0; it < 200; it++) {
		fc_quat q = random_quat(&g), p = random_quat(&g);
		fc_vec3 v = fc_v3(fc_rng_normal(&g), fc_rng_normal(&g),
		                  fc_rng_normal(&g));
		/* Inverse rotation undoes the rotation. */
		assert_vec_close(fc_quat_rotate_inv(q, fc_quat_rotate(q, v)), v,
		                 1e-14);
		/* The matrix does what the quaternion does. */
		fc_mat3 r = fc_quat_to_mat3(q);
		assert_vec_close(fc_m3_mul_v(&r, v), fc_quat_rotate(q, v), 1e-14);
		assert_vec_close(fc_m3_tmul_v(&r, v), fc_quat_rotate_inv(q, v),
		                 1e-14);
		/* Product: rotate by p, then by q. */
		assert_vec_close(fc_quat_rotate(fc_quat_mul(q, p), v),
		                 fc_quat_rotate(q, fc_quat_rotate(p, v)), 1e-14);
		/* Lengths are kept. */
		FC_ASSERT_CLOSE(fc_v3_norm(fc_quat_rotate(q, v)), fc_v3_norm(v),
		                1e-14, 0);
	}
}

static void test_matrix_round_trip(void **state)
{
	(void)state;
	fc_rng g;
	fc_rng_init(&g, 11, 2);
	for (int it = 0; it < 300; it++) {
		fc_quat q = random_quat(&g);
		fc_mat3 r = fc_quat_to_mat3(q);
		fc_quat b = fc_quat_from_mat3(&r);
		/* q and -q are one rotation: compare up to sign. */
		double s = q.w * b.w + q.x * b.x + q.y * b.y + q.z * b.z;
		FC_ASSERT_CLOSE(fabs(s), 1.0, 0, 1e-14);
		assert_true(b.w >= 0);
	}
	/* Half turns reach each branch of Shepperd's method (trace -1). */
	fc_vec3 axes[4] = {fc_v3(1, 0, 0), fc_v3(0, 1, 0), fc_v3(0, 0, 1),
	                   fc_v3(1, 1, 1)};
	for (int a = 0; a < 4; a++) {
		fc_quat q = fc_quat_from_axis_angle(axes[a], FC_PI - 1e-9);
		fc_mat3 r = fc_quat_to_mat3(q), r2;
		fc_quat b = fc_quat_from_mat3(&r);
		r2 = fc_quat_to_mat3(b);
		assert_mat_close(&r, &r2, 1e-14);
	}
	fc_mat3 id = fc_m3_identity();
	fc_quat e = fc_quat_from_mat3(&id);
	FC_ASSERT_CLOSE(e.w, 1.0, 0, 0);
}

static void test_exp(void **state)
{
	(void)state;
	fc_quat e = fc_quat_exp(fc_v3(0, 0, 0));
	FC_ASSERT_CLOSE(e.w, 1.0, 0, 0);
	FC_ASSERT_CLOSE(e.x, 0.0, 0, 0);
	/* Large angles agree with axis-angle. */
	fc_vec3 w = fc_v3(0.3, -1.2, 2.0);
	fc_quat a = fc_quat_exp(w);
	fc_quat b = fc_quat_from_axis_angle(w, fc_v3_norm(w));
	FC_ASSERT_CLOSE(a.w, b.w, 0, 1e-15);
	FC_ASSERT_CLOSE(a.x, b.x, 0, 1e-15);
	FC_ASSERT_CLOSE(a.y, b.y, 0, 1e-15);
	FC_ASSERT_CLOSE(a.z, b.z, 0, 1e-15);
	/* Small angles, on both sides of the series switch: q = (1, w/2) to
	 * first order, and the relative error of the vector part stays at
	 * round-off (no cancellation in sin(th/2)/th). */
	double th[] = {1e-3, 1.0001e-4, 0.9999e-4, 1e-6, 1e-10, 1e-300};
	for (size_t i = 0; i < sizeof th / sizeof th[0]; i++) {
		fc_vec3 u = fc_v3_scale(fc_v3_normalize(fc_v3(1, 2, -2)), th[i]);
		fc_quat q = fc_quat_exp(u);
		double s = sin(0.5 * th[i]) / th[i];
		FC_ASSERT_CLOSE(q.x, s * u.x, 1e-15, 0);
		FC_ASSERT_CLOSE(q.z, s * u.z, 1e-15, 0);
		FC_ASSERT_CLOSE(q.w, cos(0.5 * th[i]), 1e-15, 0);
		/* A small rotation moves a vector by about w x v (while the
		 * move is still above the round-off of v). */
		if (th[i] >= 1e-6) {
			fc_vec3 v = fc_v3(0.5, -1, 3);
			fc_vec3 d = fc_v3_sub(fc_quat_rotate(q, v), v);
			fc_vec3 x = fc_v3_cross(u, v);
			FC_ASSERT_CLOSE(d.x, x.x, 2 * th[i] + 1e-8, 0);
		}
	}
	/* Composition of half steps is the full step about one axis. */
	fc_quat h = fc_quat_exp(fc_v3_scale(w, 0.5));
	fc_quat f = fc_quat_mul(h, h);
	FC_ASSERT_CLOSE(f.w, a.w, 0, 1e-14);
	FC_ASSERT_CLOSE(f.y, a.y, 0, 1e-14);
}

static void test_random_rotation(void **state)
{
	(void)state;
	fc_rng g;
	fc_rng_init(&g, 3, 4);
	double mean[3][3] = {{0}};
	const int n = 4000;
	for (int it = 0; it < n; it++) {
		fc_quat q = random_quat(&g);
		double nq = sqrt(q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z);
		FC_ASSERT_CLOSE(nq, 1.0, 0, 1e-15);
		fc_mat3 r = fc_quat_to_mat3(q);
		assert_rotation(&r, 1e-14);
		for (int i = 0; i < 3; i++)
			for (int j = 0; j < 3; j++)
				mean[i][j] += r.m[i][j] / n;
	}
	/* Haar measure: every entry of R has mean 0 (sd 1/sqrt(3 n)). */
	for (int i = 0; i < 3; i++)
		for (int j = 0; j < 3; j++)
			FC_ASSERT_CLOSE(mean[i][j], 0.0, 0, 0.05);
	/* The corners of the unit cube of deviates are still rotations. */
	fc_quat q = fc_quat_random(0, 0, 0);
	FC_ASSERT_CLOSE(q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z, 1.0, 0,
	                1e-15);
	q = fc_quat_random(1, 0.999999, 0.5);
	FC_ASSERT_CLOSE(q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z, 1.0, 0,
	                1e-15);
}

/* Check A v_j = l_j v_j, ascending l, orthonormal right-handed V. */
static void check_eigen(const fc_mat3 *a, const double want[3], double tol)
{
	double l[3];
	fc_mat3 v;
	fc_m3_sym_eigen(a, l, &v);
	assert_rotation(&v, 1e-13);
	for (int j = 0; j < 3; j++) {
		FC_ASSERT_CLOSE(l[j], want[j], 0, tol);
		fc_vec3 c = fc_v3(v.m[0][j], v.m[1][j], v.m[2][j]);
		assert_vec_close(fc_m3_mul_v(a, c), fc_v3_scale(c, l[j]), tol);
	}
	assert_true(l[0] <= l[1] && l[1] <= l[2]);
}

static void test_sym_eigen(void **state)
{
	(void)state;
	fc_rng g;
	fc_rng_init(&g, 5, 6);
	const double d[3] = {-1.5, 2.0, 7.25};
	for (int it = 0; it < 100; it++) {
		/* A = Q diag(d) Q^T has eigenpairs (d_j, column j of Q). */
		fc_mat3 q = fc_quat_to_mat3(random_quat(&g));
		fc_mat3 dm = {{{d[0], 0, 0}, {0, d[1], 0}, {0, 0, d[2]}}};
		fc_mat3 qt = fc_m3_transpose(&q), t = fc_m3_mul(&q, &dm);
		fc_mat3 a = fc_m3_mul(&t, &qt);
		check_eigen(&a, d, 1e-13);
		double l[3];
		fc_mat3 v;
		fc_m3_sym_eigen(&a, l, &v);
		/* Distinct eigenvalues: the vectors are Q's columns up to
		 * sign. */
		for (int j = 0; j < 3; j++) {
			double s = v.m[0][j] * q.m[0][j] + v.m[1][j] * q.m[1][j] +
			           v.m[2][j] * q.m[2][j];
			FC_ASSERT_CLOSE(fabs(s), 1.0, 0, 1e-12);
		}
	}
	/* A double eigenvalue: any basis of its plane will do. */
	fc_mat3 q = fc_quat_to_mat3(fc_quat_from_axis_angle(fc_v3(1, 2, 3), 0.7));
	fc_mat3 dm = {{{3, 0, 0}, {0, 3, 0}, {0, 0, -2}}};
	fc_mat3 qt = fc_m3_transpose(&q), t = fc_m3_mul(&q, &dm);
	fc_mat3 a = fc_m3_mul(&t, &qt);
	check_eigen(&a, (const double[3]){-2, 3, 3}, 1e-13);
	/* Already diagonal, out of order; and the zero matrix. */
	fc_mat3 diag = {{{3, 0, 0}, {0, 1, 0}, {0, 0, 2}}};
	check_eigen(&diag, (const double[3]){1, 2, 3}, 1e-15);
	fc_mat3 zero = {{{0}}};
	check_eigen(&zero, (const double[3]){0, 0, 0}, 0);
	/* A known non-trivial one: eigenvalues 1, 2, 4 of a tridiagonal. */
	fc_mat3 tri = {{{2, 1, 0}, {1, 3, 1}, {0, 1, 2}}};
	check_eigen(&tri, (const double[3]){1, 2, 4}, 1e-14);
	/* NaN input must come back (as NaN), not loop forever. */
	fc_mat3 bad = {{{(double)NAN, 0, 0}, {0, 1, 0}, {0, 0, 1}}};
	double l[3];
	fc_mat3 v;
	fc_m3_sym_eigen(&bad, l, &v);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_matrix_basics),
		cmocka_unit_test(test_axis_angle),
		cmocka_unit_test(test_rotate_identities),
		cmocka_unit_test(test_matrix_round_trip),
		cmocka_unit_test(test_exp),
		cmocka_unit_test(test_random_rotation),
		cmocka_unit_test(test_sym_eigen),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
