/* Indexed triangle meshes: creation, growth, transforms, simple measures. */
#include "geom/geom_impl.h"

#include <limits.h>
#include <string.h>

fc_status fc_mesh_create(int nv, int nt, fc_mesh **out)
{
	FC_CHECK(out, FC_ERR_ARG, "fc_mesh_create: out is NULL");
	*out = NULL;
	FC_CHECK(nv >= 0 && nt >= 0 && nt <= INT_MAX / 3, FC_ERR_ARG,
	         "fc_mesh_create: bad capacity (%d vertices, %d triangles)",
	         nv, nt);
	fc_mesh *m = fc_calloc(1, sizeof *m);
	FC_CHECK(m, FC_ERR_NOMEM, "out of memory allocating a mesh");
	m->v = fc_malloc((size_t)nv, sizeof *m->v);
	m->t = fc_malloc((size_t)nt * 3, sizeof *m->t);
	if (!m->v || !m->t) {
		fc_mesh_destroy(&m);
		return FC_FAIL(FC_ERR_NOMEM,
		               "out of memory allocating a mesh of %d vertices "
		               "and %d triangles",
		               nv, nt);
	}
	m->cap_v = nv;
	m->cap_t = nt;
	*out = m;
	return FC_OK;
}

void fc_mesh_destroy(fc_mesh **m)
{
	if (!m || !*m)
		return;
	fc_free((*m)->v);
	fc_free((*m)->t);
	fc_free(*m);
	*m = NULL;
}

fc_status fc_mesh_copy(const fc_mesh *m, fc_mesh **out)
{
	FC_CHECK(m && out, FC_ERR_ARG, "fc_mesh_copy: NULL argument");
	FC_TRY(fc_mesh_create(m->nv, m->nt, out));
	if (m->nv)
		memcpy((*out)->v, m->v, (size_t)m->nv * sizeof *m->v);
	if (m->nt)
		memcpy((*out)->t, m->t, (size_t)m->nt * 3 * sizeof *m->t);
	(*out)->nv = m->nv;
	(*out)->nt = m->nt;
	return FC_OK;
}

/* Capacity at least `need`, growing geometrically so appends are O(1). */
static int grow_to(int cap, int need, int limit)
{
	if (need <= cap)
		return cap;
	long long c = cap > 16 ? cap : 16;
	while (c < need)
		c += c / 2 + 1;
	return c > limit ? limit : (int)c;
}

fc_status fc_mesh_reserve(fc_mesh *m, int nv, int nt)
{
	FC_CHECK(nv >= 0 && nt >= 0 && nt <= INT_MAX / 3, FC_ERR_NOMEM,
	         "mesh too large: %d vertices, %d triangles", nv, nt);
	if (nv > m->cap_v) {
		int cap = grow_to(m->cap_v, nv, INT_MAX);
		fc_vec3 *v = fc_realloc(m->v, (size_t)cap, sizeof *v);
		FC_CHECK(v, FC_ERR_NOMEM,
		         "out of memory growing a mesh to %d vertices", cap);
		m->v = v;
		m->cap_v = cap;
	}
	if (nt > m->cap_t) {
		int cap = grow_to(m->cap_t, nt, INT_MAX / 3);
		int32_t *t = fc_realloc(m->t, (size_t)cap * 3, sizeof *t);
		FC_CHECK(t, FC_ERR_NOMEM,
		         "out of memory growing a mesh to %d triangles", cap);
		m->t = t;
		m->cap_t = cap;
	}
	return FC_OK;
}

fc_status fc_mesh_add_vertex(fc_mesh *m, fc_vec3 p, int *idx)
{
	FC_CHECK(m, FC_ERR_ARG, "fc_mesh_add_vertex: mesh is NULL");
	/* A NaN vertex poisons every later measure: refuse it at the door. */
	FC_CHECK(isfinite(p.x) && isfinite(p.y) && isfinite(p.z), FC_ERR_ARG,
	         "fc_mesh_add_vertex: non-finite position (%g, %g, %g)", p.x,
	         p.y, p.z);
	FC_CHECK(m->nv < INT_MAX, FC_ERR_NOMEM, "mesh has too many vertices");
	FC_TRY(fc_mesh_reserve(m, m->nv + 1, m->nt));
	if (idx)
		*idx = m->nv;
	m->v[m->nv++] = p;
	return FC_OK;
}

fc_status fc_mesh_add_triangle(fc_mesh *m, int a, int b, int c)
{
	FC_CHECK(m, FC_ERR_ARG, "fc_mesh_add_triangle: mesh is NULL");
	FC_CHECK(a >= 0 && a < m->nv && b >= 0 && b < m->nv && c >= 0 &&
	                 c < m->nv,
	         FC_ERR_ARG,
	         "fc_mesh_add_triangle: vertex index out of range (%d, %d, %d; "
	         "%d vertices)",
	         a, b, c, m->nv);
	FC_CHECK(m->nt < INT_MAX / 3, FC_ERR_NOMEM,
	         "mesh has too many triangles");
	FC_TRY(fc_mesh_reserve(m, m->nv, m->nt + 1));
	int32_t *t = m->t + 3 * (size_t)m->nt;
	t[0] = a;
	t[1] = b;
	t[2] = c;
	m->nt++;
	return FC_OK;
}

fc_status fc_mesh_append(fc_mesh *m, const fc_mesh *src, fc_quat q, fc_vec3 t)
{
	FC_CHECK(m && src, FC_ERR_ARG, "fc_mesh_append: NULL mesh");
	/* Read the counts first: src may be m itself. */
	int nv0 = m->nv, snv = src->nv, snt = src->nt;
	FC_CHECK(snv <= INT_MAX - nv0 && snt <= INT_MAX / 3 - m->nt,
	         FC_ERR_NOMEM, "fc_mesh_append: mesh would be too large");
	FC_TRY(fc_mesh_reserve(m, nv0 + snv, m->nt + snt));
	fc_mat3 r = fc_quat_to_mat3(q);
	for (int i = 0; i < snv; i++)
		m->v[nv0 + i] = fc_v3_add(fc_m3_mul_v(&r, src->v[i]), t);
	int32_t *dst = m->t + 3 * (size_t)m->nt;
	for (size_t i = 0; i < 3 * (size_t)snt; i++)
		dst[i] = src->t[i] + nv0;
	m->nv += snv;
	m->nt += snt;
	return FC_OK;
}

/* Vertices only, as declared: a mirror (s < 0) leaves the mesh inside out,
 * and the caller decides whether to flip the triangles. */
void fc_mesh_transform(fc_mesh *m, double s, fc_quat q, fc_vec3 t)
{
	fc_mat3 r = fc_quat_to_mat3(q);
	for (int i = 0; i < m->nv; i++)
		m->v[i] = fc_v3_add(fc_m3_mul_v(&r, fc_v3_scale(m->v[i], s)), t);
}

void fc_mesh_bounds(const fc_mesh *m, fc_vec3 *lo, fc_vec3 *hi)
{
	/* An empty mesh has the degenerate box at the origin, not +-inf, so
	 * that callers computing a size get 0 rather than NaN. */
	if (m->nv == 0) {
		*lo = *hi = fc_v3(0, 0, 0);
		return;
	}
	fc_vec3 a = m->v[0], b = m->v[0];
	for (int i = 1; i < m->nv; i++) {
		fc_vec3 p = m->v[i];
		a = fc_v3(fmin(a.x, p.x), fmin(a.y, p.y), fmin(a.z, p.z));
		b = fc_v3(fmax(b.x, p.x), fmax(b.y, p.y), fmax(b.z, p.z));
	}
	*lo = a;
	*hi = b;
}

fc_status fc_mesh_validate(const fc_mesh *m, const char *who)
{
	FC_CHECK(m, FC_ERR_ARG, "%s: mesh is NULL", who);
	FC_CHECK(m->nv >= 0 && m->nt >= 0 && m->nt <= INT_MAX / 3 &&
	                 (m->v || m->nv == 0) && (m->t || m->nt == 0),
	         FC_ERR_ARG, "%s: corrupt mesh (%d vertices, %d triangles)",
	         who, m->nv, m->nt);
	for (size_t i = 0; i < 3 * (size_t)m->nt; i++)
		FC_CHECK(m->t[i] >= 0 && m->t[i] < m->nv, FC_ERR_ARG,
		         "%s: triangle %zu refers to vertex %ld of %d", who,
		         i / 3, (long)m->t[i], m->nv);
	return FC_OK;
}

fc_vec3 fc_mesh_ref_point(const fc_mesh *m)
{
	fc_vec3 lo, hi;
	fc_mesh_bounds(m, &lo, &hi);
	return fc_v3_scale(fc_v3_add(lo, hi), 0.5);
}

/* Twice the area vector of triangle i. */
static fc_vec3 tri_cross(const fc_mesh *m, int i)
{
	const int32_t *t = m->t + 3 * (size_t)i;
	fc_vec3 a = m->v[t[0]], b = m->v[t[1]], c = m->v[t[2]];
	return fc_v3_cross(fc_v3_sub(b, a), fc_v3_sub(c, a));
}

fc_vec3 fc_mesh_tri_normal(const fc_mesh *m, int i)
{
	return fc_v3_normalize(tri_cross(m, i));
}

double fc_mesh_tri_area(const fc_mesh *m, int i)
{
	return 0.5 * fc_v3_norm(tri_cross(m, i));
}

double fc_mesh_area(const fc_mesh *m)
{
	double a = 0;
	for (int i = 0; i < m->nt; i++)
		a += fc_mesh_tri_area(m, i);
	return a;
}
