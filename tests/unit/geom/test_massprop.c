/* Mass properties against analytic bodies. */
#include "geom_fixtures.h"

static void assert_inertia(const fc_mat3 *got, const fc_mat3 *want,
                           double rtol, double scale)
{
	for (int i = 0; i < 3; i++)
		for (int j = 0; j < 3; j++)
			FC_ASSERT_CLOSE(got->m[i][j], want->m[i][j], rtol,
			                rtol * scale);
}

static void test_unit_box(void **state)
{
	(void)state;
	fc_mesh *m = fx_unit_box();
	fc_mass_props mp;
	FC_ASSERT_OK(fc_mesh_mass_props(m, &mp));
	FC_ASSERT_CLOSE(mp.volume, 1.0, 1e-12, 0);
	FC_ASSERT_CLOSE(mp.area, 6.0, 1e-12, 0);
	FC_ASSERT_CLOSE(fc_mesh_area(m), 6.0, 1e-12, 0);
	FC_ASSERT_CLOSE(mp.centroid.x, 0.5, 1e-12, 0);
	FC_ASSERT_CLOSE(mp.centroid.y, 0.5, 1e-12, 0);
	FC_ASSERT_CLOSE(mp.centroid.z, 0.5, 1e-12, 0);
	/* m (a^2 + b^2) / 12 with m = 1, a = b = 1. */
	fc_mat3 want = {{{1.0 / 6, 0, 0}, {0, 1.0 / 6, 0}, {0, 0, 1.0 / 6}}};
	assert_inertia(&mp.inertia, &want, 1e-12, 1.0 / 6);
	fc_mesh_destroy(&m);
}

/* A 1 x 2 x 3 box centred at the origin, rotated by q and moved by t. */
static void test_moved_box(void **state)
{
	(void)state;
	fc_mesh *body = fx_box(fc_v3(-0.5, -1, -1.5), fc_v3(0.5, 1, 1.5));
	fc_rng g;
	fc_rng_init(&g, 1, 2);
	for (int it = 0; it < 5; it++) {
		double u1 = fc_rng_uniform(&g), u2 = fc_rng_uniform(&g);
		fc_quat q = fc_quat_random(u1, u2, fc_rng_uniform(&g));
		fc_vec3 t = fc_v3(10, -5, 3.25);
		fc_mesh *m;
		FC_ASSERT_OK(fc_mesh_create(0, 0, &m));
		/* Exercise both ways of moving a mesh. */
		if (it % 2 == 0) {
			FC_ASSERT_OK(fc_mesh_append(m, body, q, t));
		} else {
			FC_ASSERT_OK(fc_mesh_append(m, body, fc_quat_identity(),
			                            fc_v3(0, 0, 0)));
			fc_mesh_transform(m, 1.0, q, t);
		}
		fc_mass_props mp;
		FC_ASSERT_OK(fc_mesh_mass_props(m, &mp));
		FC_ASSERT_CLOSE(mp.volume, 6.0, 1e-12, 0);
		FC_ASSERT_CLOSE(mp.area, 22.0, 1e-12, 0);
		FC_ASSERT_CLOSE(mp.centroid.x, t.x, 1e-12, 0);
		FC_ASSERT_CLOSE(mp.centroid.y, t.y, 1e-12, 0);
		FC_ASSERT_CLOSE(mp.centroid.z, t.z, 1e-12, 0);
		/* I_body = m/12 diag(b^2 + c^2, a^2 + c^2, a^2 + b^2); in the
		 * world frame R I_body R^T. */
		fc_mat3 ib = {{{6.5, 0, 0}, {0, 5, 0}, {0, 0, 2.5}}};
		fc_mat3 r = fc_quat_to_mat3(q), rt = fc_m3_transpose(&r);
		fc_mat3 tmp = fc_m3_mul(&r, &ib), want = fc_m3_mul(&tmp, &rt);
		assert_inertia(&mp.inertia, &want, 1e-12, 6.5);
		/* The principal moments come back through the eigen-solver. */
		double l[3];
		fc_mat3 v;
		fc_m3_sym_eigen(&mp.inertia, l, &v);
		FC_ASSERT_CLOSE(l[0], 2.5, 1e-12, 0);
		FC_ASSERT_CLOSE(l[1], 5.0, 1e-12, 0);
		FC_ASSERT_CLOSE(l[2], 6.5, 1e-12, 0);
		fc_mesh_destroy(&m);
	}
	fc_mesh_destroy(&body);
}

/* The sign of a product of inertia: I_xy = -int x y dV. */
static void test_product_of_inertia_sign(void **state)
{
	(void)state;
	/* A 3 x 1 x 1 box along the line y = x: int x y dV > 0. With u, v
	 * along and across the box, x y = (u^2 - v^2) / 2, so
	 * int x y dV = m (a^2 - b^2) / 24 = 3 (9 - 1) / 24 = 1. */
	fc_mesh *m = fx_box(fc_v3(-1.5, -0.5, -0.5), fc_v3(1.5, 0.5, 0.5));
	fc_mesh_transform(m, 1.0,
	                  fc_quat_from_axis_angle(fc_v3(0, 0, 1), FC_PI / 4),
	                  fc_v3(0, 0, 0));
	fc_mass_props mp;
	FC_ASSERT_OK(fc_mesh_mass_props(m, &mp));
	FC_ASSERT_CLOSE(mp.inertia.m[0][1], -1.0, 1e-12, 0);
	FC_ASSERT_CLOSE(mp.inertia.m[1][0], -1.0, 1e-12, 0);
	FC_ASSERT_CLOSE(mp.inertia.m[0][2], 0.0, 0, 1e-12);
	fc_mesh_destroy(&m);
}

/* Far from the origin the bounding-box reference keeps the digits. */
static void test_far_box(void **state)
{
	(void)state;
	fc_mesh *m = fx_box(fc_v3(1e6, -2e6, 3e6), fc_v3(1e6 + 1, -2e6 + 2,
	                                                3e6 + 0.5));
	fc_mass_props mp;
	FC_ASSERT_OK(fc_mesh_mass_props(m, &mp));
	FC_ASSERT_CLOSE(mp.volume, 1.0, 1e-12, 0);
	FC_ASSERT_CLOSE(mp.centroid.y, -2e6 + 1, 1e-15, 0);
	/* m (b^2 + c^2) / 12 = (4 + 0.25) / 12. */
	FC_ASSERT_CLOSE(mp.inertia.m[0][0], 4.25 / 12, 1e-12, 0);
	FC_ASSERT_CLOSE(mp.inertia.m[0][1], 0.0, 0, 1e-12);
	fc_mesh_destroy(&m);
}

static void test_inside_out_and_flat(void **state)
{
	(void)state;
	fc_mesh *m = fx_unit_box();
	for (int i = 0; i < m->nt; i++) {
		int32_t t = m->t[3 * i + 1];
		m->t[3 * i + 1] = m->t[3 * i + 2];
		m->t[3 * i + 2] = t;
	}
	fc_mass_props mp;
	FC_ASSERT_OK(fc_mesh_mass_props(m, &mp));
	/* Signed: negative volume, the same centroid, negated inertia. */
	FC_ASSERT_CLOSE(mp.volume, -1.0, 1e-12, 0);
	FC_ASSERT_CLOSE(mp.centroid.z, 0.5, 1e-12, 0);
	FC_ASSERT_CLOSE(mp.inertia.m[1][1], -1.0 / 6, 1e-12, 0);
	fc_mesh_destroy(&m);

	/* A single triangle and an empty mesh enclose nothing. */
	FC_ASSERT_OK(fc_mesh_create(3, 1, &m));
	FC_ASSERT_OK(fc_mesh_add_vertex(m, fc_v3(0, 0, 0), NULL));
	FC_ASSERT_OK(fc_mesh_add_vertex(m, fc_v3(1, 0, 0), NULL));
	FC_ASSERT_OK(fc_mesh_add_vertex(m, fc_v3(0, 1, 0), NULL));
	FC_ASSERT_FAILS(fc_mesh_mass_props(m, &mp), FC_ERR_ARG, "no volume");
	FC_ASSERT_CLOSE(fc_mesh_area(m), 0.0, 0, 0);
	FC_ASSERT_OK(fc_mesh_add_triangle(m, 0, 1, 2));
	FC_ASSERT_FAILS(fc_mesh_mass_props(m, &mp), FC_ERR_ARG, "no volume");
	FC_ASSERT_CLOSE(fc_mesh_area(m), 0.5, 1e-15, 0);
	/* A corrupt index is caught, not followed. */
	m->t[2] = 7;
	FC_ASSERT_FAILS(fc_mesh_mass_props(m, &mp), FC_ERR_ARG, "vertex 7");
	fc_mesh_destroy(&m);
}

/* Observed order of convergence from errors at h, h/2, h/4. */
static void check_order(const double e[3], const char *what)
{
	double p1 = log2(e[0] / e[1]), p2 = log2(e[1] / e[2]);
	if (fabs(p1 - 2) > 0.2 || fabs(p2 - 2) > 0.2)
		fail_msg("%s: observed orders %.3f, %.3f, expected 2", what, p1,
		         p2);
}

static void test_sphere_convergence(void **state)
{
	(void)state;
	const double r = 1.5;
	const double v_exact = 4.0 / 3 * FC_PI * r * r * r;
	const double a_exact = 4 * FC_PI * r * r;
	double ev[3], ea[3], ei[3];
	for (int l = 0; l < 3; l++) {
		int k = 4 << l;
		fc_mesh *m = fx_sphere(k, r);
		fc_mesh_topology top;
		FC_ASSERT_OK(fc_mesh_check(m, &top));
		assert_true(top.closed && top.manifold && top.outward);
		assert_int_equal(m->nt, 20 * k * k);
		assert_int_equal(top.euler, 2);
		fc_mass_props mp;
		FC_ASSERT_OK(fc_mesh_mass_props(m, &mp));
		ev[l] = fabs(mp.volume - v_exact);
		ea[l] = fabs(mp.area - a_exact);
		/* Solid sphere: I = 2/5 m r^2 on the diagonal. */
		ei[l] = fabs(mp.inertia.m[2][2] - 0.4 * v_exact * r * r);
		FC_ASSERT_CLOSE(mp.centroid.x, 0.0, 0, 1e-12);
		/* The polyhedron is inscribed: it is smaller. */
		assert_true(mp.volume < v_exact && mp.area < a_exact);
		fc_mesh_destroy(&m);
	}
	check_order(ev, "sphere volume");
	check_order(ea, "sphere area");
	check_order(ei, "sphere inertia");
}

static void test_ellipsoid(void **state)
{
	(void)state;
	const double a = 2, b = 1.5, c = 1;
	const int k = 32;
	fc_mesh *m = fx_sphere(k, 1.0);
	for (int i = 0; i < m->nv; i++)
		m->v[i] = fc_v3(a * m->v[i].x, b * m->v[i].y, c * m->v[i].z);
	fc_mass_props mp;
	FC_ASSERT_OK(fc_mesh_mass_props(m, &mp));
	double v = 4.0 / 3 * FC_PI * a * b * c;
	/* The discretisation error of this mesh (k^-2, see above) is 5.4e-4
	 * relative for the volume and 9.0e-4 for the moments; allow 1.5e-3. */
	const double tol = 1.5e-3;
	FC_ASSERT_CLOSE(mp.volume, v, tol, 0);
	FC_ASSERT_CLOSE(mp.inertia.m[0][0], v * (b * b + c * c) / 5, tol, 0);
	FC_ASSERT_CLOSE(mp.inertia.m[1][1], v * (a * a + c * c) / 5, tol, 0);
	FC_ASSERT_CLOSE(mp.inertia.m[2][2], v * (a * a + b * b) / 5, tol, 0);
	/* The mesh has the three mirror symmetries of the ellipsoid. */
	FC_ASSERT_CLOSE(mp.inertia.m[0][1], 0.0, 0, 1e-12);
	FC_ASSERT_CLOSE(mp.inertia.m[0][2], 0.0, 0, 1e-12);
	FC_ASSERT_CLOSE(mp.inertia.m[1][2], 0.0, 0, 1e-12);
	FC_ASSERT_CLOSE(mp.centroid.y, 0.0, 0, 1e-12);
	fc_mesh_destroy(&m);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_unit_box),
		cmocka_unit_test(test_moved_box),
		cmocka_unit_test(test_product_of_inertia_sign),
		cmocka_unit_test(test_far_box),
		cmocka_unit_test(test_inside_out_and_flat),
		cmocka_unit_test(test_sphere_convergence),
		cmocka_unit_test(test_ellipsoid),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
