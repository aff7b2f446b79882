/* SH shapes: evaluation, volume, and meshing on a subdivided icosahedron. */
#include "shape/shape_impl.h"

#include <math.h>
#include <string.h>

fc_status fc_shape_create(int degree, fc_shape **out)
{
	*out = NULL;
	FC_CHECK(degree >= 0 && degree <= FC_SH_MAX_DEGREE, FC_ERR_ARG,
	         "spherical-harmonic degree %d outside [0, %d]", degree,
	         FC_SH_MAX_DEGREE);
	fc_shape *s;
	FC_CALLOC(s, 1);
	s->degree = degree;
	s->coef = fc_calloc((size_t)fc_sh_count(degree), sizeof *s->coef);
	if (!s->coef) {
		fc_free(s);
		return FC_FAIL(FC_ERR_NOMEM, "out of memory");
	}
	*out = s;
	return FC_OK;
}

void fc_shape_destroy(fc_shape **s)
{
	if (!s || !*s)
		return;
	fc_free((*s)->coef);
	fc_free(*s);
	*s = NULL;
}

double fc_shape_radius(const fc_shape *s, fc_vec3 u)
{
	double y[(FC_SH_MAX_DEGREE + 1) * (FC_SH_MAX_DEGREE + 1)];
	fc_sh_basis(s->degree, u, y);
	double r = 0;
	for (int j = 0, n = fc_sh_count(s->degree); j < n; j++)
		r += s->coef[j] * y[j];
	return r;
}

double fc_shape_radius_fn(void *user, fc_vec3 u)
{
	return fc_shape_radius(user, u);
}

static double cube_fn(void *user, fc_vec3 u)
{
	double r = fc_shape_radius(user, u);
	return r * r * r / 3.0;
}

double fc_shape_volume(const fc_shape *s)
{
	/* r^3 has degree 3L: Gauss-Legendre with > 3L/2 nodes and > 3L phi
	 * steps integrates it exactly. */
	int nt = 2 * s->degree + 8, np = 4 * s->degree + 8;
	return fc_sphere_quadrature(nt, np, cube_fn, (void *)s);
}

void fc_shape_radius_range(const fc_shape *s, double *rmin, double *rmax)
{
	/* The Fibonacci lattice of fc_sphere_fibonacci, generated on the fly. */
	const int n = 6000;
	const double ga = FC_PI * (3.0 - sqrt(5.0));
	double lo = INFINITY, hi = -INFINITY;
	for (int i = 0; i < n; i++) {
		double z = 1.0 - (2.0 * i + 1.0) / n;
		double w = sqrt(fmax(0.0, 1.0 - z * z)), a = ga * i;
		double r = fc_shape_radius(s, fc_v3(w * cos(a), w * sin(a), z));
		lo = fmin(lo, r);
		hi = fmax(hi, r);
	}
	*rmin = lo;
	*rmax = hi;
}

/* ---------------------------------------------------------------- icosphere */

typedef struct edge_map {
	uint64_t *key;
	int *val;
	size_t cap;
} edge_map;

static int edge_mid(edge_map *em, fc_mesh *m, int a, int b, int *mid)
{
	if (a > b) {
		int t = a;
		a = b;
		b = t;
	}
	uint64_t k = ((uint64_t)a << 32) | (uint64_t)b;
	size_t h = (size_t)((k * 0x9E3779B97F4A7C15ULL) >> 17) & (em->cap - 1);
	while (em->val[h] >= 0) {
		if (em->key[h] == k) {
			*mid = em->val[h];
			return FC_OK;
		}
		h = (h + 1) & (em->cap - 1);
	}
	fc_vec3 p = fc_v3_normalize(fc_v3_scale(fc_v3_add(m->v[a], m->v[b]), 0.5));
	int idx;
	FC_TRY(fc_mesh_add_vertex(m, p, &idx));
	em->key[h] = k;
	em->val[h] = idx;
	*mid = idx;
	return FC_OK;
}

static fc_status subdivide(fc_mesh *m, fc_mesh **out)
{
	fc_mesh *n = NULL;
	fc_status st = FC_OK;
	edge_map em = {0};
	FC_TRY(fc_mesh_create(m->nv + 3 * m->nt / 2, 4 * m->nt, &n));
	for (int i = 0; i < m->nv; i++)
		FC_TRY_GOTO(st, fc_mesh_add_vertex(n, m->v[i], NULL), fail);
	em.cap = 1;
	while (em.cap < (size_t)(3 * m->nt))
		em.cap <<= 1;
	em.key = fc_malloc(em.cap, sizeof *em.key);
	em.val = fc_malloc(em.cap, sizeof *em.val);
	FC_CHECK_GOTO(st, em.key && em.val, FC_ERR_NOMEM, fail, "out of memory");
	for (size_t i = 0; i < em.cap; i++)
		em.val[i] = -1;
	for (int t = 0; t < m->nt; t++) {
		int a = m->t[3 * t], b = m->t[3 * t + 1], c = m->t[3 * t + 2];
		int ab, bc, ca;
		FC_TRY_GOTO(st, edge_mid(&em, n, a, b, &ab), fail);
		FC_TRY_GOTO(st, edge_mid(&em, n, b, c, &bc), fail);
		FC_TRY_GOTO(st, edge_mid(&em, n, c, a, &ca), fail);
		FC_TRY_GOTO(st, fc_mesh_add_triangle(n, a, ab, ca), fail);
		FC_TRY_GOTO(st, fc_mesh_add_triangle(n, b, bc, ab), fail);
		FC_TRY_GOTO(st, fc_mesh_add_triangle(n, c, ca, bc), fail);
		FC_TRY_GOTO(st, fc_mesh_add_triangle(n, ab, bc, ca), fail);
	}
	fc_free(em.key);
	fc_free(em.val);
	*out = n;
	return FC_OK;
fail:
	fc_free(em.key);
	fc_free(em.val);
	fc_mesh_destroy(&n);
	return st;
}

fc_status fc_icosphere(int level, fc_mesh **out)
{
	*out = NULL;
	FC_CHECK(level >= 0 && level <= 9, FC_ERR_ARG,
	         "icosphere level %d outside [0, 9]", level);
	const double p = (1.0 + sqrt(5.0)) / 2.0;
	const double v[12][3] = {{-1, p, 0}, {1, p, 0},  {-1, -p, 0}, {1, -p, 0},
	                         {0, -1, p}, {0, 1, p},  {0, -1, -p}, {0, 1, -p},
	                         {p, 0, -1}, {p, 0, 1},  {-p, 0, -1}, {-p, 0, 1}};
	const int f[20][3] = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10},
	                      {0, 10, 11}, {1, 5, 9}, {5, 11, 4},  {11, 10, 2},
	                      {10, 7, 6}, {7, 1, 8},  {3, 9, 4},   {3, 4, 2},
	                      {3, 2, 6},  {3, 6, 8},  {3, 8, 9},   {4, 9, 5},
	                      {2, 4, 11}, {6, 2, 10}, {8, 6, 7},   {9, 8, 1}};
	fc_mesh *m;
	FC_TRY(fc_mesh_create(12, 20, &m));
	fc_status st = FC_OK;
	for (int i = 0; i < 12; i++)
		FC_TRY_GOTO(st,
		            fc_mesh_add_vertex(m, fc_v3_normalize(fc_v3(v[i][0],
		                                                        v[i][1],
		                                                        v[i][2])),
		                               NULL),
		            fail);
	for (int i = 0; i < 20; i++)
		FC_TRY_GOTO(st, fc_mesh_add_triangle(m, f[i][0], f[i][1], f[i][2]),
		            fail);
	for (int l = 0; l < level; l++) {
		fc_mesh *n = NULL;
		FC_TRY_GOTO(st, subdivide(m, &n), fail);
		fc_mesh_destroy(&m);
		m = n;
	}
	*out = m;
	return FC_OK;
fail:
	fc_mesh_destroy(&m);
	return st;
}

fc_status fc_mesh_radial(const fc_mesh *sphere, fc_radial_fn fn, void *user,
                         fc_mesh **out)
{
	*out = NULL;
	fc_mesh *m;
	FC_TRY(fc_mesh_copy(sphere, &m));
	int bad = -1;
	double rbad = 0;
	for (int i = 0; i < m->nv; i++) {
		double r = fn(user, sphere->v[i]);
		if (!(r > 0) || !isfinite(r)) {
			if (bad < 0) {
				bad = i;
				rbad = r;
			}
			continue;
		}
		m->v[i] = fc_v3_scale(sphere->v[i], r);
	}
	if (bad >= 0) {
		fc_vec3 u = sphere->v[bad];
		fc_mesh_destroy(&m);
		return FC_FAIL(FC_ERR_ARG,
		               "radius %g <= 0 in direction (%.3f, %.3f, %.3f): "
		               "not a valid star-shaped body",
		               rbad, u.x, u.y, u.z);
	}
	*out = m;
	return FC_OK;
}

fc_status fc_shape_mesh(const fc_shape *s, int level, fc_mesh **out)
{
	fc_mesh *sphere;
	FC_TRY(fc_icosphere(level, &sphere));
	fc_status st = fc_mesh_radial(sphere, fc_shape_radius_fn, (void *)s, out);
	fc_mesh_destroy(&sphere);
	FC_TRY(st);
	return FC_OK;
}

fc_status fc_shape_mesh_sphere(double r, int level, fc_mesh **out)
{
	FC_CHECK(r > 0, FC_ERR_ARG, "sphere radius %g must be positive", r);
	FC_TRY(fc_icosphere(level, out));
	fc_mesh_transform(*out, r, fc_quat_identity(), fc_v3(0, 0, 0));
	return FC_OK;
}
