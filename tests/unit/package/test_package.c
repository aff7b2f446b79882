/* Packages: presets, holes, exact distances, rims, case-file input. */
#include "fc_test.h"

#include <string.h>

#include "fruitcool/package.h"

static void test_presets(void **state)
{
	(void)state;
	fc_package *p;
	FC_ASSERT_OK(fc_package_create_preset("supervent", &p));
	FC_ASSERT_OK(fc_package_check(p));
	double f;
	double a = fc_package_open_area(p, FC_WALL_XLO, &f);
	assert_true(f > 0.035 && f < 0.045);
	/* four stadium slots 85 x 10.3 mm */
	const double sw = 0.0103;
	FC_ASSERT_CLOSE(a, 4 * ((0.085 - sw) * sw + FC_PI * 0.25 * sw * sw), 1e-12,
	                0);
	FC_ASSERT_CLOSE(fc_package_open_area(p, FC_WALL_XHI, NULL), a, 1e-12, 0);
	assert_int_equal(p->wall[FC_WALL_YLO].nholes, 0);
	assert_false(p->wall[FC_WALL_LID].present);
	fc_vec3 lo, hi;
	fc_package_inner(p, &lo, &hi);
	FC_ASSERT_CLOSE(hi.x - lo.x, 0.390, 1e-12, 0);
	FC_ASSERT_CLOSE(hi.z - lo.z, 0.265, 1e-12, 0);
	fc_package_set_lid(p, 1);
	fc_package_inner(p, &lo, &hi);
	FC_ASSERT_CLOSE(hi.z - lo.z, 0.260, 1e-12, 0);
	fc_package_destroy(&p);
	assert_null(p);
	FC_ASSERT_OK(fc_package_create_preset("bin", &p));
	FC_ASSERT_CLOSE(p->hi.x, 1.2, 0, 0);
	fc_package_destroy(&p);
	FC_ASSERT_FAILS(fc_package_create_preset("crate", &p), FC_ERR_ARG,
	                "unknown package preset 'crate'");
}

static void test_hole_sdf(void **state)
{
	(void)state;
	fc_hole c = {FC_HOLE_CIRCLE, 0.1, 0.1, 0.02, 0.02, 0};
	FC_ASSERT_CLOSE(fc_hole_sdf(&c, 0.1, 0.1), -0.01, 1e-15, 0);
	FC_ASSERT_CLOSE(fc_hole_sdf(&c, 0.13, 0.1), 0.02, 1e-15, 0);
	fc_hole s = {FC_HOLE_SLOT, 0, 0, 0.08, 0.01, 0};
	FC_ASSERT_CLOSE(fc_hole_sdf(&s, 0.0, 0.0), -0.005, 1e-15, 0);
	FC_ASSERT_CLOSE(fc_hole_sdf(&s, 0.05, 0.0), 0.01, 1e-14, 0);
	FC_ASSERT_CLOSE(fc_hole_sdf(&s, 0.0, 0.01), 0.005, 1e-15, 0);
	FC_ASSERT_CLOSE(fc_hole_area(&s), 0.07 * 0.01 + FC_PI * 2.5e-5, 1e-14, 0);
	/* a slot turned by 90 degrees */
	s.angle = FC_PI / 2;
	FC_ASSERT_CLOSE(fc_hole_sdf(&s, 0.0, 0.05), 0.01, 1e-12, 0);
	fc_hole r = {FC_HOLE_RECT, 0, 0, 0.04, 0.02, 0};
	FC_ASSERT_CLOSE(fc_hole_sdf(&r, 0.03, 0.02), hypot(0.01, 0.01), 1e-14, 0);
	FC_ASSERT_CLOSE(fc_hole_sdf(&r, 0.0, 0.0), -0.01, 1e-15, 0);
}

static void test_wall_sdf(void **state)
{
	(void)state;
	fc_package *p;
	FC_ASSERT_OK(fc_package_create_preset("supervent", &p));
	const fc_wall *w = &p->wall[FC_WALL_XLO];
	const fc_hole *h = &w->holes[0]; /* centred (75, 30) mm, 85 x 10.3 */
	/* in the board away from holes: distance to the nearer face */
	FC_ASSERT_CLOSE(fc_wall_sdf(w, fc_v3(0.001, 0.15, 0.13), NULL), -0.001,
	                1e-12, 0);
	/* in front of the inner face */
	FC_ASSERT_CLOSE(fc_wall_sdf(w, fc_v3(0.02, 0.15, 0.13), NULL), 0.015,
	                1e-12, 0);
	/* in the middle of a hole, inside the board thickness: the rim is
	 * the slot's half-width away */
	FC_ASSERT_CLOSE(h->h, 0.0103, 1e-15, 0);
	FC_ASSERT_CLOSE(fc_wall_sdf(w, fc_v3(0.0025, h->u, h->v), NULL),
	                0.5 * h->h, 1e-12, 0);
	/* in front of a hole: distance to the rim edge */
	FC_ASSERT_CLOSE(fc_wall_sdf(w, fc_v3(0.005 + 0.003, h->u, h->v), NULL),
	                hypot(0.003, 0.5 * h->h), 1e-12, 0);
	assert_false(fc_package_inside_solid(p, fc_v3(0.0025, h->u, h->v)));
	assert_true(fc_package_inside_solid(p, fc_v3(0.0025, h->u, h->v + 0.006)));
	/* gradients against central differences */
	fc_rng g;
	fc_rng_init(&g, 4, 0);
	for (int i = 0; i < 500; i++) {
		fc_vec3 x = fc_v3(-0.01 + 0.04 * fc_rng_uniform(&g),
		                  h->u - 0.06 + 0.12 * fc_rng_uniform(&g),
		                  h->v - 0.02 + 0.04 * fc_rng_uniform(&g));
		fc_vec3 gr;
		fc_wall_sdf(w, x, &gr);
		const double e = 1e-7;
		for (int k = 0; k < 3; k++) {
			fc_vec3 a = x, b = x;
			fc_v3_set(&a, k, fc_v3_get(x, k) + e);
			fc_v3_set(&b, k, fc_v3_get(x, k) - e);
			double fd = (fc_wall_sdf(w, a, NULL) - fc_wall_sdf(w, b, NULL)) /
			            (2 * e);
			/* skip the few points on a kink of the distance */
			if (fabs(fd) < 1.0 + 1e-6 && fabs(fabs(fd) - 1.0) > 1e-3 &&
			    fabs(fd) > 1e-3)
				FC_ASSERT_CLOSE(fd, fc_v3_get(gr, k), 0, 2e-4);
		}
		FC_ASSERT_CLOSE(fc_v3_norm(gr), 1.0, 1e-9, 0);
	}
	fc_package_destroy(&p);
}

static void test_rims(void **state)
{
	(void)state;
	fc_package *p;
	FC_ASSERT_OK(fc_package_create_preset("supervent", &p));
	const fc_wall *w = &p->wall[FC_WALL_XHI];
	fc_vec3 *pts;
	int n;
	FC_ASSERT_OK(fc_wall_rim_points(w, 0.0015, &pts, &n));
	assert_true(n > 4 * 2 * 100);
	for (int i = 0; i < n; i++) {
		double s = fc_wall_sdf(w, pts[i], NULL);
		FC_ASSERT_CLOSE(s, 0, 0, 1e-12);
		double u, v, d;
		fc_wall_local(w, pts[i], &u, &v, &d);
		assert_true(fabs(d) < 1e-12 || fabs(d - w->thickness) < 1e-12);
	}
	fc_free(pts);
	FC_ASSERT_OK(fc_wall_rim_points(&p->wall[FC_WALL_FLOOR], 0.001, &pts, &n));
	assert_int_equal(n, 0);
	fc_package_destroy(&p);
}

static void test_params(void **state)
{
	(void)state;
	fc_params prm;
	fc_params_default(&prm);
	FC_ASSERT_OK(fc_params_load_string(&prm,
	        "[package]\npreset = open-box\nlength = 0.5\nlid = yes\n"
	        "hole = x- circle 150 135 40 40\nhole = x+ rect 150 135 60 20 30\n",
	        "p.ini"));
	fc_package *p;
	FC_ASSERT_OK(fc_package_from_params(&prm, &p));
	FC_ASSERT_CLOSE(p->hi.x, 0.5, 0, 0);
	assert_true(p->wall[FC_WALL_LID].present);
	assert_int_equal(p->wall[FC_WALL_XLO].nholes, 1);
	assert_int_equal(p->wall[FC_WALL_XHI].nholes, 1);
	FC_ASSERT_CLOSE(p->wall[FC_WALL_XHI].holes[0].angle, FC_PI / 6, 1e-14, 0);
	fc_package_destroy(&p);

	/* vents scaled */
	fc_params_default(&prm);
	FC_ASSERT_OK(fc_params_set(&prm, "package.vent_scale=1.5"));
	FC_ASSERT_OK(fc_package_from_params(&prm, &p));
	FC_ASSERT_CLOSE(p->wall[FC_WALL_XLO].holes[0].h, 1.5 * 0.0103, 1e-14, 0);
	fc_package_destroy(&p);

	/* bad geometry */
	fc_params_default(&prm);
	FC_ASSERT_OK(fc_params_set(&prm, "package.hole=x- circle 10 10 40 40"));
	FC_ASSERT_FAILS(fc_package_from_params(&prm, &p), FC_ERR_ARG,
	                "wall x-, hole 1");
	fc_params_default(&prm);
	FC_ASSERT_OK(fc_params_load_string(&prm,
	        "[package]\nhole = y- circle 100 100 40 40\n"
	        "hole = y- slot 120 100 60 10\n", "q.ini"));
	FC_ASSERT_FAILS(fc_package_from_params(&prm, &p), FC_ERR_ARG,
	                "holes 1 and 2 overlap");
	fc_params_default(&prm);
	FC_ASSERT_OK(fc_params_set(&prm, "package.hole=side circle 1 1 1 1"));
	FC_ASSERT_FAILS(fc_package_from_params(&prm, &p), FC_ERR_PARSE,
	                "unknown wall 'side'");
	fc_params_default(&prm);
	FC_ASSERT_OK(fc_params_set(&prm, "package.hole=lid circle 100 100 10 10"));
	FC_ASSERT_FAILS(fc_package_from_params(&prm, &p), FC_ERR_ARG,
	                "not present");
	fc_params_default(&prm);
	FC_ASSERT_OK(fc_params_set(&prm, "package.board=0.19"));
	FC_ASSERT_FAILS(fc_package_from_params(&prm, &p), FC_ERR_ARG,
	                "no inner space");
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_presets),
		cmocka_unit_test(test_hole_sdf),
		cmocka_unit_test(test_wall_sdf),
		cmocka_unit_test(test_rims),
		cmocka_unit_test(test_params),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
