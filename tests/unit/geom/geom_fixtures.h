/* Meshes with known answers, shared by the geom unit tests. */
#ifndef FC_GEOM_FIXTURES_H
#define FC_GEOM_FIXTURES_H

#include <string.h>

#include "fc_test.h"

/* The 12 outward triangles of a box over the 8 corners i = x + 2y + 4z. */
static const int fx_box_tri[12][3] = {
	{0, 2, 3}, {0, 3, 1}, /* z = lo */
	{4, 5, 7}, {4, 7, 6}, /* z = hi */
	{0, 1, 5}, {0, 5, 4}, /* y = lo */
	{2, 6, 7}, {2, 7, 3}, /* y = hi */
	{0, 4, 6}, {0, 6, 2}, /* x = lo */
	{1, 3, 7}, {1, 7, 5}, /* x = hi */
};

/* Append the box [lo, hi] to m. */
static inline void fx_add_box(fc_mesh *m, fc_vec3 lo, fc_vec3 hi)
{
	int base = m->nv;
	for (int i = 0; i < 8; i++)
		FC_ASSERT_OK(fc_mesh_add_vertex(
			m,
			fc_v3(i & 1 ? hi.x : lo.x, i & 2 ? hi.y : lo.y,
			      i & 4 ? hi.z : lo.z),
			NULL));
	for (int i = 0; i < 12; i++)
		FC_ASSERT_OK(fc_mesh_add_triangle(m, base + fx_box_tri[i][0],
		                                  base + fx_box_tri[i][1],
		                                  base + fx_box_tri[i][2]));
}

static inline fc_mesh *fx_box(fc_vec3 lo, fc_vec3 hi)
{
	fc_mesh *m;
	FC_ASSERT_OK(fc_mesh_create(8, 12, &m));
	fx_add_box(m, lo, hi);
	return m;
}

static inline fc_mesh *fx_unit_box(void)
{
	return fx_box(fc_v3(0, 0, 0), fc_v3(1, 1, 1));
}

/*
 * A geodesic sphere of radius r: each face of an icosahedron cut into k^2
 * triangles, every vertex projected onto the sphere, and the copies of the
 * points on shared edges welded. Edge length ~ 1.05 r / k.
 */
static inline fc_mesh *fx_sphere(int k, double r)
{
	static const int face[20][3] = {
		{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
		{1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
		{3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
		{4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1},
	};
	const double p = (1 + sqrt(5.0)) / 2;
	const fc_vec3 ico[12] = {
		{-1, p, 0}, {1, p, 0}, {-1, -p, 0}, {1, -p, 0},
		{0, -1, p}, {0, 1, p}, {0, -1, -p}, {0, 1, -p},
		{p, 0, -1}, {p, 0, 1}, {-p, 0, -1}, {-p, 0, 1},
	};
	fc_mesh *m;
	FC_ASSERT_OK(fc_mesh_create(20 * (k + 1) * (k + 2) / 2, 20 * k * k, &m));
	for (int f = 0; f < 20; f++) {
		fc_vec3 a = ico[face[f][0]], b = ico[face[f][1]], c = ico[face[f][2]];
		int base = m->nv;
		/* Point (i, j) of the face: a + i/k (b - a) + j/k (c - a). */
		for (int j = 0; j <= k; j++)
			for (int i = 0; i + j <= k; i++) {
				fc_vec3 q = fc_v3_add(
					a, fc_v3_add(fc_v3_scale(fc_v3_sub(b, a),
					                         (double)i / k),
					             fc_v3_scale(fc_v3_sub(c, a),
					                         (double)j / k)));
				FC_ASSERT_OK(fc_mesh_add_vertex(
					m, fc_v3_scale(fc_v3_normalize(q), r), NULL));
			}
		/* Row j starts at index j (k + 1) - j (j - 1) / 2. */
#define FX_ID(i, j) (base + (j) * (k + 1) - (j) * ((j) - 1) / 2 + (i))
		for (int j = 0; j < k; j++)
			for (int i = 0; i + j < k; i++) {
				FC_ASSERT_OK(fc_mesh_add_triangle(
					m, FX_ID(i, j), FX_ID(i + 1, j),
					FX_ID(i, j + 1)));
				if (i + j + 1 < k)
					FC_ASSERT_OK(fc_mesh_add_triangle(
						m, FX_ID(i + 1, j),
						FX_ID(i + 1, j + 1),
						FX_ID(i, j + 1)));
			}
#undef FX_ID
	}
	FC_ASSERT_OK(fc_mesh_weld(m, 1e-9 * r));
	return m;
}

/* Write `n` bytes to a file in the test's scratch directory. */
static inline const char *fx_write_file(const char *dir, const char *name,
                                        const void *data, size_t n)
{
	static char path[1024];
	snprintf(path, sizeof path, "%s/%s", dir, name);
	FILE *f = fopen(path, "wb");
	if (!f)
		fail_msg("cannot write %s", path);
	if (n && fwrite(data, 1, n, f) != n)
		fail_msg("cannot write %s", path);
	fclose(f);
	return path;
}

#endif
