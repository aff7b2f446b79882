/* Mesh building, topology checks and welding. */
#include "geom_fixtures.h"

static void test_build(void **state)
{
	(void)state;
	fc_mesh *m = NULL;
	fc_mesh_destroy(&m); /* NULL is fine */
	fc_mesh_destroy(NULL);
	FC_ASSERT_OK(fc_mesh_create(0, 0, &m));
	int i0, i1, i2;
	FC_ASSERT_OK(fc_mesh_add_vertex(m, fc_v3(0, 0, 0), &i0));
	FC_ASSERT_OK(fc_mesh_add_vertex(m, fc_v3(2, 0, 0), &i1));
	FC_ASSERT_OK(fc_mesh_add_vertex(m, fc_v3(0, 3, 0), &i2));
	assert_int_equal(i2, 2);
	FC_ASSERT_OK(fc_mesh_add_triangle(m, i0, i1, i2));
	FC_ASSERT_FAILS(fc_mesh_add_triangle(m, 0, 1, 3), FC_ERR_ARG,
	                "out of range");
	FC_ASSERT_FAILS(fc_mesh_add_vertex(m, fc_v3((double)NAN, 0, 0), NULL),
	                FC_ERR_ARG, "non-finite");
	fc_mesh_destroy(&m);
	FC_ASSERT_FAILS(fc_mesh_create(-1, 0, &m), FC_ERR_ARG, "capacity");
	assert_null(m);
	FC_ASSERT_OK(fc_mesh_create(3, 1, &m));
	FC_ASSERT_OK(fc_mesh_add_vertex(m, fc_v3(0, 0, 0), NULL));
	FC_ASSERT_OK(fc_mesh_add_vertex(m, fc_v3(2, 0, 0), NULL));
	FC_ASSERT_OK(fc_mesh_add_vertex(m, fc_v3(0, 3, 0), NULL));
	FC_ASSERT_OK(fc_mesh_add_triangle(m, 0, 1, 2));

	fc_vec3 n = fc_mesh_tri_normal(m, 0);
	FC_ASSERT_CLOSE(n.z, 1.0, 0, 1e-15);
	FC_ASSERT_CLOSE(fc_mesh_tri_area(m, 0), 3.0, 1e-15, 0);
	/* Growth far past the initial capacity. */
	for (int i = 0; i < 1000; i++) {
		FC_ASSERT_OK(fc_mesh_add_vertex(m, fc_v3(i, i, 1), NULL));
		FC_ASSERT_OK(fc_mesh_add_triangle(m, 0, 1, m->nv - 1));
	}
	assert_int_equal(m->nv, 1003);
	assert_int_equal(m->nt, 1001);
	fc_vec3 lo, hi;
	fc_mesh_bounds(m, &lo, &hi);
	FC_ASSERT_CLOSE(hi.x, 999.0, 0, 0);
	FC_ASSERT_CLOSE(lo.z, 0.0, 0, 0);
	/* A deep copy, then appending a mesh to itself. */
	fc_mesh *c;
	FC_ASSERT_OK(fc_mesh_copy(m, &c));
	c->v[0].x = 5;
	FC_ASSERT_CLOSE(m->v[0].x, 0.0, 0, 0);
	FC_ASSERT_OK(fc_mesh_append(c, c, fc_quat_identity(), fc_v3(0, 0, 10)));
	assert_int_equal(c->nv, 2006);
	assert_int_equal(c->nt, 2002);
	assert_int_equal(c->t[3 * 1001], 1003);
	FC_ASSERT_CLOSE(c->v[1003].z, 10.0, 0, 0);
	fc_mesh_destroy(&c);
	fc_mesh_destroy(&m);
	assert_null(m);

	/* Degenerate: a zero normal and area. */
	FC_ASSERT_OK(fc_mesh_create(3, 1, &m));
	for (int i = 0; i < 3; i++)
		FC_ASSERT_OK(fc_mesh_add_vertex(m, fc_v3(i, 2 * i, 0), NULL));
	FC_ASSERT_OK(fc_mesh_add_triangle(m, 0, 1, 2));
	n = fc_mesh_tri_normal(m, 0);
	FC_ASSERT_CLOSE(fc_v3_norm(n), 0.0, 0, 0);
	FC_ASSERT_CLOSE(fc_mesh_tri_area(m, 0), 0.0, 0, 0);
	fc_mesh_bounds(m, &lo, &hi);
	m->nv = 0;
	fc_mesh_bounds(m, &lo, &hi);
	FC_ASSERT_CLOSE(hi.x, 0.0, 0, 0);
	fc_mesh_destroy(&m);
}

static fc_mesh_topology check(const fc_mesh *m)
{
	fc_mesh_topology t;
	FC_ASSERT_OK(fc_mesh_check(m, &t));
	return t;
}

static void test_closed_box(void **state)
{
	(void)state;
	fc_mesh *m = fx_unit_box();
	fc_mesh_topology t = check(m);
	assert_true(t.closed && t.manifold && t.oriented && t.outward);
	assert_int_equal(t.boundary_edges, 0);
	assert_int_equal(t.nonmanifold_edges, 0);
	assert_int_equal(t.misoriented_edges, 0);
	assert_int_equal(t.nonmanifold_vertices, 0);
	assert_int_equal(t.degenerate_triangles, 0);
	assert_int_equal(t.unused_vertices, 0);
	assert_int_equal(t.components, 1);
	assert_int_equal(t.euler, 2);
	FC_ASSERT_OK(fc_mesh_require_closed(m, "box"));
	/* A second, disjoint box: two components, Euler 4. */
	fx_add_box(m, fc_v3(3, 0, 0), fc_v3(4, 1, 1));
	t = check(m);
	assert_true(t.closed && t.manifold && t.outward);
	assert_int_equal(t.components, 2);
	assert_int_equal(t.euler, 4);
	/* An extra vertex nobody uses and a triangle with a repeated one. */
	FC_ASSERT_OK(fc_mesh_add_vertex(m, fc_v3(9, 9, 9), NULL));
	FC_ASSERT_OK(fc_mesh_add_triangle(m, 0, 0, 1));
	t = check(m);
	assert_int_equal(t.unused_vertices, 1);
	assert_int_equal(t.degenerate_triangles, 1);
	assert_true(t.closed);
	fc_mesh_destroy(&m);
}

static void test_open_box(void **state)
{
	(void)state;
	fc_mesh *m = fx_unit_box();
	m->nt--; /* drop the last triangle */
	fc_mesh_topology t = check(m);
	assert_false(t.closed);
	assert_false(t.outward);
	assert_true(t.manifold && t.oriented);
	assert_int_equal(t.boundary_edges, 3);
	assert_int_equal(t.euler, 1); /* a disc */
	FC_ASSERT_FAILS(fc_mesh_require_closed(m, "pear.stl"), FC_ERR_ARG,
	                "pear.stl: mesh is not closed: 3 boundary edges");
	fc_mesh_destroy(&m);
}

static void test_flipped_triangle(void **state)
{
	(void)state;
	fc_mesh *m = fx_unit_box();
	int32_t tmp = m->t[4];
	m->t[4] = m->t[5];
	m->t[5] = tmp;
	fc_mesh_topology t = check(m);
	assert_true(t.closed && t.manifold);
	assert_false(t.oriented);
	assert_false(t.outward);
	assert_int_equal(t.misoriented_edges, 3);
	FC_ASSERT_FAILS(fc_mesh_require_closed(m, NULL), FC_ERR_ARG,
	                "mesh: mesh is not consistently oriented: 3 "
	                "misoriented edges");
	fc_mesh_destroy(&m);
}

static void test_inside_out(void **state)
{
	(void)state;
	fc_mesh *m = fx_unit_box();
	for (int i = 0; i < m->nt; i++) {
		int32_t tmp = m->t[3 * i];
		m->t[3 * i] = m->t[3 * i + 1];
		m->t[3 * i + 1] = tmp;
	}
	fc_mesh_topology t = check(m);
	assert_true(t.closed && t.manifold && t.oriented);
	assert_false(t.outward);
	FC_ASSERT_FAILS(fc_mesh_require_closed(m, "apple"), FC_ERR_ARG,
	                "apple: mesh is inside out");
	fc_mesh_destroy(&m);
}

static void test_nonmanifold(void **state)
{
	(void)state;
	/* Two boxes sharing the edge x = y = 1: welded, that edge has four
	 * triangles and its two ends join two fans each. */
	fc_mesh *m = fx_unit_box();
	fx_add_box(m, fc_v3(1, 1, 0), fc_v3(2, 2, 1));
	FC_ASSERT_OK(fc_mesh_weld(m, 0));
	assert_int_equal(m->nv, 14);
	fc_mesh_topology t = check(m);
	assert_false(t.manifold);
	assert_false(t.closed);
	assert_true(t.oriented);
	assert_int_equal(t.nonmanifold_edges, 1);
	assert_int_equal(t.nonmanifold_vertices, 2);
	assert_int_equal(t.boundary_edges, 0);
	assert_int_equal(t.components, 1);
	FC_ASSERT_FAILS(fc_mesh_require_closed(m, "pair"), FC_ERR_ARG,
	                "1 edges shared by more than two triangles");
	fc_mesh_destroy(&m);

	/* Two boxes sharing only a corner: a non-manifold vertex, no bad
	 * edge. */
	m = fx_unit_box();
	fx_add_box(m, fc_v3(1, 1, 1), fc_v3(2, 2, 2));
	FC_ASSERT_OK(fc_mesh_weld(m, 0));
	t = check(m);
	assert_false(t.manifold);
	assert_true(t.closed && t.oriented && t.outward);
	assert_int_equal(t.nonmanifold_edges, 0);
	assert_int_equal(t.nonmanifold_vertices, 1);
	assert_int_equal(t.components, 2);
	FC_ASSERT_FAILS(fc_mesh_require_closed(m, "pair"), FC_ERR_ARG,
	                "1 vertices joining separate fans");
	fc_mesh_destroy(&m);
}

static void test_empty_and_large(void **state)
{
	(void)state;
	fc_mesh *m;
	FC_ASSERT_OK(fc_mesh_create(0, 0, &m));
	fc_mesh_topology t = check(m);
	assert_false(t.outward);
	assert_int_equal(t.components, 0);
	FC_ASSERT_FAILS(fc_mesh_require_closed(m, "nothing"), FC_ERR_ARG,
	                "no triangles");
	fc_mesh_destroy(&m);
	/* A sphere of 82k triangles: a genus-0 closed surface. */
	m = fx_sphere(64, 1.0);
	double t0 = fc_time_now();
	t = check(m);
	double dt = fc_time_now() - t0;
	assert_true(t.closed && t.manifold && t.oriented && t.outward);
	assert_int_equal(t.euler, 2);
	assert_int_equal(t.components, 1);
	/* Linear time: far below a second even in a sanitizer build. */
	assert_true(dt < 0.5);
	fc_mesh_destroy(&m);
}

static void test_weld(void **state)
{
	(void)state;
	/* A box as a triangle soup, every corner copied and jittered by
	 * up to 1e-8. */
	fc_mesh *box = fx_unit_box(), *m;
	FC_ASSERT_OK(fc_mesh_create(36, 12, &m));
	fc_rng g;
	fc_rng_init(&g, 9, 9);
	for (int i = 0; i < 12; i++) {
		for (int k = 0; k < 3; k++) {
			fc_vec3 p = box->v[box->t[3 * i + k]];
			p.x += 1e-8 * (fc_rng_uniform(&g) - 0.5);
			p.y += 1e-8 * (fc_rng_uniform(&g) - 0.5);
			FC_ASSERT_OK(fc_mesh_add_vertex(m, p, NULL));
		}
		FC_ASSERT_OK(fc_mesh_add_triangle(m, 3 * i, 3 * i + 1, 3 * i + 2));
	}
	fc_mesh_topology t = check(m);
	assert_int_equal(t.boundary_edges, 36);
	/* Too small a tolerance merges nothing... */
	FC_ASSERT_OK(fc_mesh_weld(m, 1e-12));
	assert_int_equal(m->nv, 36);
	/* ...a right one restores the box. */
	FC_ASSERT_OK(fc_mesh_weld(m, 1e-6));
	assert_int_equal(m->nv, 8);
	assert_int_equal(m->nt, 12);
	t = check(m);
	assert_true(t.closed && t.manifold && t.outward);
	FC_ASSERT_FAILS(fc_mesh_weld(m, -1), FC_ERR_ARG, "tolerance");
	FC_ASSERT_FAILS(fc_mesh_weld(m, (double)NAN), FC_ERR_ARG, "tolerance");
	m->v[2].z = (double)INFINITY; /* as a transform by a huge scale can leave */
	FC_ASSERT_FAILS(fc_mesh_weld(m, 1e-6), FC_ERR_ARG, "vertex 2");
	fc_mesh_destroy(&m);

	/* A sliver whose two close corners merge is dropped, and so is the
	 * vertex no longer used. */
	FC_ASSERT_OK(fc_mesh_copy(box, &m));
	int a;
	FC_ASSERT_OK(fc_mesh_add_vertex(m, fc_v3(1 + 1e-9, 1, 1), &a));
	FC_ASSERT_OK(fc_mesh_add_vertex(m, fc_v3(5, 5, 5), NULL));
	FC_ASSERT_OK(fc_mesh_add_triangle(m, 0, 7, a));
	FC_ASSERT_OK(fc_mesh_weld(m, 1e-6));
	assert_int_equal(m->nv, 8);
	assert_int_equal(m->nt, 12);
	/* A huge tolerance collapses everything. */
	FC_ASSERT_OK(fc_mesh_weld(m, 10));
	assert_int_equal(m->nv, 0);
	assert_int_equal(m->nt, 0);
	fc_mesh_destroy(&m);

	/* Greedy, not transitive: points 0.6 tol apart on a line. */
	FC_ASSERT_OK(fc_mesh_create(0, 0, &m));
	for (int i = 0; i < 3; i++)
		FC_ASSERT_OK(fc_mesh_add_vertex(m, fc_v3(0.6 * i, 0, 0), NULL));
	FC_ASSERT_OK(fc_mesh_add_vertex(m, fc_v3(0, 5, 0), NULL));
	FC_ASSERT_OK(fc_mesh_add_vertex(m, fc_v3(0, 0, 5), NULL));
	FC_ASSERT_OK(fc_mesh_add_triangle(m, 0, 3, 4));
	FC_ASSERT_OK(fc_mesh_add_triangle(m, 1, 3, 4));
	FC_ASSERT_OK(fc_mesh_add_triangle(m, 2, 3, 4));
	FC_ASSERT_OK(fc_mesh_weld(m, 1.0));
	assert_int_equal(m->nv, 4); /* 0.6 joined 0, 1.2 stayed */
	assert_int_equal(m->nt, 3);
	fc_mesh_destroy(&m);
	fc_mesh_destroy(&box);
}

/* Every allocation failing in turn: an error, never a leak or a crash. */
static void test_alloc_failures(void **state)
{
	(void)state;
	fc_mesh *s = fx_sphere(4, 1.0);
	for (long n = 1; n < 40; n++) {
		fc_mesh *m;
		FC_ASSERT_OK(fc_mesh_copy(s, &m));
		fc_mesh_topology t;
		fc_alloc_fail_after(n);
		fc_status st = fc_mesh_check(m, &t);
		fc_status sw = fc_mesh_weld(m, 1e-3);
		fc_alloc_fail_after(0);
		assert_true(st == FC_OK || st == FC_ERR_NOMEM);
		assert_true(sw == FC_OK || sw == FC_ERR_NOMEM);
		/* A failed weld leaves the mesh as it was. */
		if (sw != FC_OK)
			assert_int_equal(m->nv, s->nv);
		fc_mesh_destroy(&m);
	}
	fc_mesh_destroy(&s);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_build),
		cmocka_unit_test(test_closed_box),
		cmocka_unit_test(test_open_box),
		cmocka_unit_test(test_flipped_triangle),
		cmocka_unit_test(test_inside_out),
		cmocka_unit_test(test_nonmanifold),
		cmocka_unit_test(test_empty_and_large),
		cmocka_unit_test(test_weld),
		cmocka_unit_test(test_alloc_failures),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
