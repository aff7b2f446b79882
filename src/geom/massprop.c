/*
 * Mass properties of a closed triangle mesh by the divergence theorem.
 *
 * Each triangle (a, b, c), taken relative to a reference point r, closes a
 * tetrahedron (r, a, b, c) of signed volume det[a b c] / 6; summing them
 * gives the enclosed volume exactly, whatever r is, when the mesh is closed.
 * On the same tetrahedron (Tonon 2005), with S = a + b + c,
 *
 *   int x dV       = V_t S / 4,
 *   int x_i x_j dV = V_t / 20 (sum_k v_k,i v_k,j + S_i S_j).
 *
 * The reference point is the centre of the bounding box rather than the
 * origin: for a mesh far from the origin the terms then stay of the size of
 * the body and do not cancel (a fruit at x = 1e3 m keeps 1e-9 relative
 * accuracy instead of losing six digits).
 *
 * The integrals are signed: for an inside-out mesh the volume is negative,
 * the centroid is still right, and the inertia comes out negated, so that
 * it stays the inertia of `volume` units of mass.
 */
#include "geom/geom_impl.h"

#include <math.h>

double fc_mesh_signed_volume(const fc_mesh *m)
{
	fc_vec3 r = fc_mesh_ref_point(m);
	double v6 = 0;
	for (int i = 0; i < m->nt; i++) {
		const int32_t *t = m->t + 3 * (size_t)i;
		fc_vec3 a = fc_v3_sub(m->v[t[0]], r);
		fc_vec3 b = fc_v3_sub(m->v[t[1]], r);
		fc_vec3 c = fc_v3_sub(m->v[t[2]], r);
		v6 += fc_v3_dot(a, fc_v3_cross(b, c));
	}
	return v6 / 6;
}

fc_status fc_mesh_mass_props(const fc_mesh *m, fc_mass_props *mp)
{
	FC_CHECK(mp, FC_ERR_ARG, "fc_mesh_mass_props: mp is NULL");
	FC_TRY(fc_mesh_validate(m, "fc_mesh_mass_props"));
	fc_vec3 lo, hi;
	fc_mesh_bounds(m, &lo, &hi);
	fc_vec3 r = fc_v3_scale(fc_v3_add(lo, hi), 0.5);
	double v6 = 0, area2 = 0;
	fc_vec3 s1 = fc_v3(0, 0, 0);
	double s2[3][3] = {{0}};
	for (int i = 0; i < m->nt; i++) {
		const int32_t *t = m->t + 3 * (size_t)i;
		fc_vec3 p[3];
		for (int k = 0; k < 3; k++)
			p[k] = fc_v3_sub(m->v[t[k]], r);
		fc_vec3 n = fc_v3_cross(fc_v3_sub(p[1], p[0]),
		                        fc_v3_sub(p[2], p[0]));
		area2 += fc_v3_norm(n);
		double det = fc_v3_dot(p[0], fc_v3_cross(p[1], p[2]));
		fc_vec3 s = fc_v3_add(fc_v3_add(p[0], p[1]), p[2]);
		v6 += det;
		s1 = fc_v3_axpy(s1, det, s);
		double q[3][3];
		for (int a = 0; a < 3; a++)
			for (int b = a; b < 3; b++) {
				double sum = fc_v3_get(s, a) * fc_v3_get(s, b);
				for (int k = 0; k < 3; k++)
					sum += fc_v3_get(p[k], a) *
					       fc_v3_get(p[k], b);
				q[a][b] = sum;
			}
		for (int a = 0; a < 3; a++)
			for (int b = a; b < 3; b++)
				s2[a][b] += det * q[a][b];
	}
	double vol = v6 / 6;
	double ext = fmax(hi.x - lo.x, fmax(hi.y - lo.y, hi.z - lo.z));
	/* Round-off leaves a flat or open mesh with a volume of order
	 * eps L^3, not exactly 0: treat that as no volume too. */
	FC_CHECK(isfinite(vol) && fabs(vol) > 1e-14 * ext * ext * ext,
	         FC_ERR_ARG,
	         "mesh encloses no volume (signed volume %g, %d triangles)",
	         vol, m->nt);
	/* Offset of the centroid from r, and second moments about r. */
	fc_vec3 d = fc_v3_scale(s1, 1.0 / (24 * vol));
	double c[3][3];
	for (int a = 0; a < 3; a++)
		for (int b = a; b < 3; b++) {
			/* Parallel-axis shift from r to the centroid. */
			c[a][b] = s2[a][b] / 120 -
			          vol * fc_v3_get(d, a) * fc_v3_get(d, b);
			c[b][a] = c[a][b];
		}
	double tr = c[0][0] + c[1][1] + c[2][2];
	for (int a = 0; a < 3; a++)
		for (int b = 0; b < 3; b++)
			mp->inertia.m[a][b] = (a == b ? tr : 0) - c[a][b];
	mp->volume = vol;
	mp->area = 0.5 * area2;
	mp->centroid = fc_v3_add(r, d);
	return FC_OK;
}
