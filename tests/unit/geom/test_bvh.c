/* BVH ray casting and closest-point queries. */
#include "geom_fixtures.h"

#include <pthread.h>

/* An independent oracle: project onto the plane; if that falls outside the
 * triangle, the answer is on one of its edges. */
static fc_vec3 seg_point(fc_vec3 p, fc_vec3 a, fc_vec3 b)
{
	fc_vec3 ab = fc_v3_sub(b, a);
	double l2 = fc_v3_norm2(ab);
	double t = l2 > 0 ? fc_v3_dot(fc_v3_sub(p, a), ab) / l2 : 0;
	return fc_v3_axpy(a, fmin(fmax(t, 0), 1), ab);
}

static fc_vec3 ref_closest(fc_vec3 p, fc_vec3 a, fc_vec3 b, fc_vec3 c)
{
	fc_vec3 n = fc_v3_cross(fc_v3_sub(b, a), fc_v3_sub(c, a));
	double n2 = fc_v3_norm2(n);
	if (n2 > 0) {
		fc_vec3 q = fc_v3_axpy(p, -fc_v3_dot(n, fc_v3_sub(p, a)) / n2, n);
		if (fc_v3_dot(fc_v3_cross(fc_v3_sub(b, a), fc_v3_sub(q, a)), n) >= 0 &&
		    fc_v3_dot(fc_v3_cross(fc_v3_sub(c, b), fc_v3_sub(q, b)), n) >= 0 &&
		    fc_v3_dot(fc_v3_cross(fc_v3_sub(a, c), fc_v3_sub(q, c)), n) >= 0)
			return q;
	}
	fc_vec3 e[3] = {seg_point(p, a, b), seg_point(p, b, c),
	                seg_point(p, c, a)};
	int k = 0;
	for (int i = 1; i < 3; i++)
		if (fc_v3_norm2(fc_v3_sub(p, e[i])) < fc_v3_norm2(fc_v3_sub(p, e[k])))
			k = i;
	return e[k];
}

static fc_bvh *bvh_of(const fc_mesh *m)
{
	fc_bvh *b;
	FC_ASSERT_OK(fc_bvh_create(m, &b));
	return b;
}

static int cast(const fc_bvh *b, fc_vec3 o, fc_vec3 d, double tmin,
                fc_ray_hit *h, int max)
{
	int n;
	fc_bvh_ray_all(b, o, fc_v3_normalize(d), tmin, h, max, &n);
	return n;
}

static void test_box_rays(void **state)
{
	(void)state;
	fc_mesh *m = fx_unit_box();
	fc_bvh *b = bvh_of(m);
	fc_ray_hit h[8];
	/* Straight through: in by x = 0 (triangles 8, 9), out by x = 1. */
	assert_int_equal(cast(b, fc_v3(-1, 0.3, 0.4), fc_v3(1, 0, 0), 0, h, 8), 2);
	FC_ASSERT_CLOSE(h[0].t, 1.0, 1e-14, 0);
	FC_ASSERT_CLOSE(h[1].t, 2.0, 1e-14, 0);
	assert_true(h[0].entering && !h[1].entering);
	assert_true(h[0].tri == 8 || h[0].tri == 9);
	assert_true(h[1].tri == 10 || h[1].tri == 11);
	/* Through the diagonals that split the bottom and top faces. */
	assert_int_equal(cast(b, fc_v3(0.5, 0.5, -1), fc_v3(0, 0, 1), 0, h, 8), 2);
	assert_true(h[0].entering && !h[1].entering);
	/* Through two edges of the box, and through two corners. */
	assert_int_equal(cast(b, fc_v3(-1, -1, 0.5), fc_v3(1, 1, 0), 0, h, 8), 2);
	FC_ASSERT_CLOSE(h[0].t, sqrt(2.0), 1e-14, 0);
	FC_ASSERT_CLOSE(h[1].t, 2 * sqrt(2.0), 1e-14, 0);
	assert_true(h[0].entering && !h[1].entering);
	assert_int_equal(cast(b, fc_v3(-1, -1, -1), fc_v3(1, 1, 1), 0, h, 8), 2);
	FC_ASSERT_CLOSE(h[0].t, sqrt(3.0), 1e-14, 0);
	FC_ASSERT_CLOSE(h[1].t, 2 * sqrt(3.0), 1e-14, 0);
	/* In the plane of the bottom face: in and out through its edges. */
	assert_int_equal(cast(b, fc_v3(-1, 0.5, 0), fc_v3(1, 0, 0), 0, h, 8), 2);
	assert_true(h[0].entering && !h[1].entering);
	/* Grazing the edge x = z = 1 from outside: it touches, it does not
	 * cross, and counting crossings must still say "outside". */
	assert_int_equal(cast(b, fc_v3(0, 0.5, 2), fc_v3(1, 0, -1), 0, h, 8), 0);
	/* Missing, and pointing away. */
	assert_int_equal(cast(b, fc_v3(-1, 2, 0.5), fc_v3(1, 0, 0), 0, h, 8), 0);
	assert_int_equal(cast(b, fc_v3(-1, 0.5, 0.5), fc_v3(-1, 0, 0), 0, h, 8), 0);
	/* From inside, and tmin skipping the only hit. */
	assert_int_equal(cast(b, fc_v3(0.5, 0.5, 0.5), fc_v3(1, 0, 0), 0, h, 8), 1);
	FC_ASSERT_CLOSE(h[0].t, 0.5, 1e-14, 0);
	assert_false(h[0].entering);
	assert_int_equal(cast(b, fc_v3(0.5, 0.5, 0.5), fc_v3(1, 0, 0), 0.6, h, 8),
	                 0);
	/* More hits than room: the count is still the total. */
	assert_int_equal(cast(b, fc_v3(-1, 0.3, 0.4), fc_v3(1, 0, 0), 0, h, 1), 2);
	FC_ASSERT_CLOSE(h[0].t, 1.0, 1e-14, 0);
	assert_int_equal(cast(b, fc_v3(-1, 0.3, 0.4), fc_v3(1, 0, 0), 0, NULL, 0),
	                 2);
	/* A zero direction gives nothing. */
	int n;
	fc_bvh_ray_all(b, fc_v3(0, 0, 0), fc_v3(0, 0, 0), 0, h, 8, &n);
	assert_int_equal(n, 0);
	fc_bvh_destroy(&b);
	assert_null(b);
	fc_bvh_destroy(&b);
	fc_mesh_destroy(&m);
}

static void test_sphere_rays(void **state)
{
	(void)state;
	const double r = 2.0;
	fc_mesh *m = fx_sphere(8, r);
	fc_bvh *b = bvh_of(m);
	fc_ray_hit h[16];
	fc_rng g;
	fc_rng_init(&g, 21, 0);
	/* From inside: one hit, leaving, between the inscribed radius (0.977 r
	 * at the icosahedron's corners) and r. */
	for (int i = 0; i < 500; i++) {
		fc_vec3 d = fc_v3(fc_rng_normal(&g), fc_rng_normal(&g),
		                  fc_rng_normal(&g));
		assert_int_equal(cast(b, fc_v3(0.01, 0.02, -0.03), d, 0, h, 16), 1);
		assert_false(h[0].entering);
		assert_true(h[0].t > 0.95 * r && h[0].t < 1.02 * r);
	}
	/* Exactly through every vertex, from the centre and from outside: the
	 * triangles meeting there give one hit. */
	for (int v = 0; v < m->nv; v++) {
		fc_vec3 d = fc_v3_normalize(m->v[v]);
		assert_int_equal(cast(b, fc_v3(0, 0, 0), d, 0, h, 16), 1);
		FC_ASSERT_CLOSE(h[0].t, r, 1e-13, 0);
		assert_int_equal(cast(b, fc_v3_scale(d, -3 * r), d, 0, h, 16), 2);
		assert_true(h[0].entering && !h[1].entering);
		FC_ASSERT_CLOSE(h[1].t - h[0].t, 2 * r, 1e-13, 0);
	}
	/* Parity of the crossings tells inside from outside. */
	for (int i = 0; i < 2000; i++) {
		fc_vec3 o = fc_v3(4 * fc_rng_uniform(&g) - 2,
		                  4 * fc_rng_uniform(&g) - 2,
		                  4 * fc_rng_uniform(&g) - 2);
		double ro = fc_v3_norm(o);
		if (ro > 0.95 * r && ro < 1.01 * r)
			continue; /* between the polyhedron and the sphere */
		fc_vec3 d = fc_v3(fc_rng_normal(&g), fc_rng_normal(&g),
		                  fc_rng_normal(&g));
		int n = cast(b, o, d, 0, h, 16);
		assert_int_equal(n % 2, ro < r);
		for (int k = 0; k < n; k++) {
			/* Crossings alternate in and out, in order. */
			assert_int_equal(h[k].entering, (k + (ro < r)) % 2 == 0);
			if (k)
				assert_true(h[k].t > h[k - 1].t);
		}
	}
	fc_bvh_destroy(&b);
	fc_mesh_destroy(&m);
}

/* One triangle: against the oracle and a dense sampling of it. */
static void test_triangle_closest(void **state)
{
	(void)state;
	fc_rng g;
	fc_rng_init(&g, 4, 4);
	fc_mesh *m;
	FC_ASSERT_OK(fc_mesh_create(3, 1, &m));
	m->nv = 3;
	FC_ASSERT_OK(fc_mesh_add_triangle(m, 0, 1, 2));
	for (int it = 0; it < 200; it++) {
		fc_vec3 *v = m->v, p;
		for (int k = 0; k < 3; k++)
			v[k] = fc_v3(fc_rng_normal(&g), fc_rng_normal(&g),
			             fc_rng_normal(&g));
		if (it % 10 == 0)
			v[2] = fc_v3_add(v[0], fc_v3_scale(fc_v3_sub(v[1], v[0]),
			                                   1.5)); /* flat */
		if (it % 10 == 1)
			v[1] = v[0]; /* two corners at one point */
		p = fc_v3(2 * fc_rng_normal(&g), 2 * fc_rng_normal(&g),
		          2 * fc_rng_normal(&g));
		fc_bvh *b = bvh_of(m);
		fc_vec3 q;
		double dq = fc_bvh_closest(b, p, &q, NULL);
		fc_bvh_destroy(&b);
		FC_ASSERT_CLOSE(dq, fc_v3_norm(fc_v3_sub(p, q)), 1e-14, 0);
		fc_vec3 r = ref_closest(p, v[0], v[1], v[2]);
		FC_ASSERT_CLOSE(dq, fc_v3_norm(fc_v3_sub(p, r)), 1e-12, 1e-12);
		/* No sample is closer, and some sample is about as close. */
		double best = HUGE_VAL;
		const int ns = 60;
		for (int i = 0; i <= ns; i++)
			for (int j = 0; i + j <= ns; j++) {
				fc_vec3 s = fc_v3_add(
					v[0],
					fc_v3_add(fc_v3_scale(fc_v3_sub(v[1], v[0]),
					                      (double)i / ns),
					          fc_v3_scale(fc_v3_sub(v[2], v[0]),
					                      (double)j / ns)));
				double ds = fc_v3_norm(fc_v3_sub(p, s));
				assert_true(dq <= ds + 1e-12);
				best = fmin(best, ds);
			}
		assert_true(best - dq < 0.1);
	}
	fc_mesh_destroy(&m);
}

static void test_closest(void **state)
{
	(void)state;
	fc_mesh *m = fx_unit_box();
	fc_bvh *b = bvh_of(m);
	fc_vec3 q;
	int tri;
	FC_ASSERT_CLOSE(fc_bvh_closest(b, fc_v3(2, 0.5, 0.25), &q, &tri), 1.0,
	                1e-15, 0);
	FC_ASSERT_CLOSE(q.x, 1.0, 0, 1e-15);
	FC_ASSERT_CLOSE(q.z, 0.25, 0, 1e-15);
	assert_true(tri == 10 || tri == 11);
	FC_ASSERT_CLOSE(fc_bvh_closest(b, fc_v3(0.5, 0.6, 0.2), &q, &tri), 0.2,
	                1e-15, 0);
	assert_true(tri == 0 || tri == 1);
	FC_ASSERT_CLOSE(fc_bvh_closest(b, fc_v3(2, 2, 2), NULL, NULL),
	                sqrt(3.0), 1e-15, 0);
	fc_bvh_destroy(&b);
	fc_mesh_destroy(&m);

	/* A sphere against brute force over every triangle. */
	m = fx_sphere(8, 1.0);
	fc_mesh_transform(m, 1.0, fc_quat_identity(), fc_v3(0.3, 0, -0.2));
	b = bvh_of(m);
	fc_rng g;
	fc_rng_init(&g, 8, 8);
	for (int it = 0; it < 300; it++) {
		double s = it < 150 ? 1.5 : 0.1; /* far and near the surface */
		fc_vec3 p = fc_v3_scale(fc_v3(fc_rng_normal(&g), fc_rng_normal(&g),
		                              fc_rng_normal(&g)),
		                        s);
		if (it >= 150)
			p = fc_v3_add(p, m->v[it % m->nv]);
		double best = HUGE_VAL;
		for (int i = 0; i < m->nt; i++) {
			const int32_t *t = m->t + 3 * i;
			fc_vec3 c = ref_closest(p, m->v[t[0]], m->v[t[1]],
			                        m->v[t[2]]);
			best = fmin(best, fc_v3_norm(fc_v3_sub(p, c)));
		}
		double d = fc_bvh_closest(b, p, &q, &tri);
		FC_ASSERT_CLOSE(d, best, 1e-12, 1e-14);
		FC_ASSERT_CLOSE(fc_v3_norm(fc_v3_sub(p, q)), d, 1e-14, 1e-300);
		assert_true(tri >= 0 && tri < m->nt);
	}
	fc_bvh_destroy(&b);
	fc_mesh_destroy(&m);
}

static void test_odd_meshes(void **state)
{
	(void)state;
	/* Empty: nothing to hit, nothing close. */
	fc_mesh *m;
	FC_ASSERT_OK(fc_mesh_create(0, 0, &m));
	fc_bvh *b = bvh_of(m);
	fc_ray_hit h[4];
	assert_int_equal(cast(b, fc_v3(0, 0, 0), fc_v3(1, 0, 0), 0, h, 4), 0);
	int tri = 5;
	assert_true(isinf(fc_bvh_closest(b, fc_v3(0, 0, 0), NULL, &tri)));
	assert_int_equal(tri, -1);
	fc_bvh_destroy(&b);
	/* 3000 copies of one triangle: identical centroids must not stop the
	 * build or deepen it past its stack. */
	FC_ASSERT_OK(fc_mesh_add_vertex(m, fc_v3(0, 0, 0), NULL));
	FC_ASSERT_OK(fc_mesh_add_vertex(m, fc_v3(1, 0, 0), NULL));
	FC_ASSERT_OK(fc_mesh_add_vertex(m, fc_v3(0, 1, 0), NULL));
	for (int i = 0; i < 3000; i++)
		FC_ASSERT_OK(fc_mesh_add_triangle(m, 0, 1, 2));
	b = bvh_of(m);
	assert_int_equal(cast(b, fc_v3(0.2, 0.2, 1), fc_v3(0, 0, -1), 0, h, 4), 1);
	FC_ASSERT_CLOSE(fc_bvh_closest(b, fc_v3(0.2, 0.2, 1), NULL, NULL), 1.0,
	                1e-15, 0);
	fc_bvh_destroy(&b);
	/* A thin strip of 2000 triangles along x: a long, skewed tree. */
	fc_mesh_destroy(&m);
	FC_ASSERT_OK(fc_mesh_create(0, 0, &m));
	for (int i = 0; i <= 1000; i++) {
		double x = i * i * 1e-3; /* uneven spacing */
		FC_ASSERT_OK(fc_mesh_add_vertex(m, fc_v3(x, 0, 0), NULL));
		FC_ASSERT_OK(fc_mesh_add_vertex(m, fc_v3(x, 1, 0), NULL));
		if (i > 0) {
			int a = 2 * i - 2;
			FC_ASSERT_OK(fc_mesh_add_triangle(m, a, a + 2, a + 3));
			FC_ASSERT_OK(fc_mesh_add_triangle(m, a, a + 3, a + 1));
		}
	}
	b = bvh_of(m);
	assert_int_equal(cast(b, fc_v3(500.5, 0.5, 1), fc_v3(0, 0, -1), 0, h, 4),
	                 1);
	assert_true(h[0].entering);
	fc_bvh_destroy(&b);
	/* Non-finite vertices are refused. */
	m->v[3].y = (double)NAN;
	FC_ASSERT_FAILS(fc_bvh_create(m, &b), FC_ERR_ARG, "vertex 3");
	assert_null(b);
	fc_mesh_destroy(&m);
}

/* Several threads querying one BVH get the serial answers. */
#define NQ 400
typedef struct job {
	const fc_bvh *b;
	const fc_vec3 *o, *d;
	double t[NQ], dist[NQ];
	int n[NQ];
} job;

static void run_queries(job *j)
{
	for (int i = 0; i < NQ; i++) {
		fc_ray_hit h[4];
		fc_bvh_ray_all(j->b, j->o[i], j->d[i], 0, h, 4, &j->n[i]);
		j->t[i] = j->n[i] > 0 ? h[0].t : -1;
		j->dist[i] = fc_bvh_closest(j->b, j->o[i], NULL, NULL);
	}
}

static void *thread_main(void *arg)
{
	run_queries(arg);
	return NULL;
}

static void test_threads(void **state)
{
	(void)state;
	fc_mesh *m = fx_sphere(10, 1.0);
	fc_bvh *b = bvh_of(m);
	static fc_vec3 o[NQ], d[NQ];
	fc_rng g;
	fc_rng_init(&g, 77, 0);
	for (int i = 0; i < NQ; i++) {
		o[i] = fc_v3(2 * fc_rng_uniform(&g) - 1, 2 * fc_rng_uniform(&g) - 1,
		             2 * fc_rng_uniform(&g) - 1);
		d[i] = fc_v3_normalize(fc_v3(fc_rng_normal(&g), fc_rng_normal(&g),
		                             fc_rng_normal(&g)));
	}
	static job serial, par[4];
	serial.b = b;
	serial.o = o;
	serial.d = d;
	run_queries(&serial);
	pthread_t th[4];
	for (int k = 0; k < 4; k++) {
		par[k] = serial;
		/* Clear the copied answers: the threads must redo them. */
		memset(par[k].n, 0xff, sizeof par[k].n);
		memset(par[k].t, 0xff, sizeof par[k].t);
		memset(par[k].dist, 0xff, sizeof par[k].dist);
		assert_int_equal(pthread_create(&th[k], NULL, thread_main, &par[k]),
		                 0);
	}
	for (int k = 0; k < 4; k++) {
		pthread_join(th[k], NULL);
		assert_memory_equal(par[k].n, serial.n, sizeof serial.n);
		assert_memory_equal(par[k].t, serial.t, sizeof serial.t);
		assert_memory_equal(par[k].dist, serial.dist, sizeof serial.dist);
	}
	fc_bvh_destroy(&b);
	fc_mesh_destroy(&m);
}

static void test_bvh_alloc_failures(void **state)
{
	(void)state;
	fc_mesh *m = fx_sphere(2, 1.0);
	for (long n = 1; n < 8; n++) {
		fc_bvh *b;
		fc_alloc_fail_after(n);
		fc_status st = fc_bvh_create(m, &b);
		fc_alloc_fail_after(0);
		assert_true(st == FC_OK || st == FC_ERR_NOMEM);
		fc_bvh_destroy(&b);
	}
	fc_mesh_destroy(&m);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_box_rays),
		cmocka_unit_test(test_sphere_rays),
		cmocka_unit_test(test_triangle_closest),
		cmocka_unit_test(test_closest),
		cmocka_unit_test(test_odd_meshes),
		cmocka_unit_test(test_threads),
		cmocka_unit_test(test_bvh_alloc_failures),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
