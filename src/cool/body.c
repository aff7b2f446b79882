/* The discretisations of one fruit: the radial (volume-equivalent sphere)
 * and the voxel (the fruit's own shape) models. */
#include "cool/cool_impl.h"

#include <math.h>
#include <string.h>

#include "fruitcool/shape.h"

void fc_cool_body_free(fc_cool_body *b)
{
	if (!b)
		return;
	fc_free(b->cap);
	fc_free(b->mass);
	fc_free(b->T);
	fc_free(b->T1);
	fc_free(b->T2);
	fc_free(b->Ta);
	fc_free(b->diag0);
	fc_free(b->g_r);
	fc_free(b->nbr);
	fc_free(b->nbr_g);
	fc_free(b->s_node);
	fc_free(b->s_area);
	fc_free(b->s_h);
	fc_free(b->s_hm);
	fc_free(b->s_d);
	fc_free(b->s_ts);
	fc_free(b->s_ta);
	fc_free(b->a_diag);
	fc_free(b->rhs);
	fc_free(b->r);
	fc_free(b->z);
	fc_free(b->p);
	fc_free(b->q);
	memset(b, 0, sizeof *b);
}

/* Node arrays shared by both models. */
static fc_status alloc_nodes(fc_cool_body *b, int nn, int ns)
{
	b->nn = nn;
	b->ns = ns;
	FC_CALLOC(b->cap, nn);
	FC_CALLOC(b->mass, nn);
	FC_CALLOC(b->T, nn);
	FC_CALLOC(b->T1, nn);
	FC_CALLOC(b->T2, nn);
	FC_CALLOC(b->Ta, nn);
	FC_CALLOC(b->diag0, nn);
	FC_CALLOC(b->a_diag, nn);
	FC_CALLOC(b->rhs, nn);
	FC_CALLOC(b->s_node, ns);
	FC_CALLOC(b->s_area, ns);
	FC_CALLOC(b->s_h, ns);
	FC_CALLOC(b->s_hm, ns);
	FC_CALLOC(b->s_d, ns);
	FC_CALLOC(b->s_ts, ns);
	FC_CALLOC(b->s_ta, ns);
	return FC_OK;
}

/* Triangle area, centroid and outward normal of a mesh triangle. */
static void tri_geom(const fc_mesh *m, int t, double *a, fc_vec3 *c,
                     fc_vec3 *n)
{
	fc_vec3 p0 = m->v[m->t[3 * t]], p1 = m->v[m->t[3 * t + 1]],
	        p2 = m->v[m->t[3 * t + 2]];
	fc_vec3 cr = fc_v3_cross(fc_v3_sub(p1, p0), fc_v3_sub(p2, p0));
	*a = 0.5 * fc_v3_norm(cr);
	*c = fc_v3_scale(fc_v3_add(fc_v3_add(p0, p1), p2), 1.0 / 3.0);
	*n = fc_v3_normalize(cr);
}

static double tri_area_of(const fc_cool_fruit *f, int t)
{
	if (f->tri_area)
		return f->tri_area[t];
	double a;
	fc_vec3 c, n;
	tri_geom(f->mesh, t, &a, &c, &n);
	return a;
}

/* Volume, area, mass and the mean coefficients of a fruit, from what it
 * gives and, where it leaves a value at 0, from its mesh and tri_h. */
static fc_status fruit_sizes(const fc_cool_opts *o, const fc_cool_fruit *f,
                             fc_cool_body *b, double *hm_mean)
{
	double V = f->volume, A = f->area;
	if ((V <= 0 || A <= 0) && f->mesh) {
		fc_mass_props mp;
		FC_TRY(fc_mesh_mass_props(f->mesh, &mp));
		if (V <= 0)
			V = mp.volume;
		if (A <= 0)
			A = mp.area;
	}
	FC_CHECK(V > 0 && A > 0, FC_ERR_ARG,
	         "fruit %d: volume and area must be positive (or give a mesh)",
	         f->id);
	double h = f->h_mean, hm = f->hm_mean;
	int need_h = h <= 0 && f->tri_h, need_hm = hm <= 0 && f->tri_hm;
	if ((need_h || need_hm) && f->ntri > 0) {
		FC_CHECK(f->tri_area || f->mesh, FC_ERR_ARG,
		         "fruit %d: tri_h or tri_hm without tri_area or mesh",
		         f->id);
		double sa = 0, sh = 0, shm = 0;
		for (int t = 0; t < f->ntri; t++) {
			double a = tri_area_of(f, t);
			sa += a;
			if (need_h)
				sh += a * f->tri_h[t];
			if (need_hm)
				shm += a * f->tri_hm[t];
		}
		if (need_h)
			h = sh / sa;
		if (need_hm)
			hm = shm / sa;
	}
	FC_CHECK(h > 0 && isfinite(h), FC_ERR_ARG,
	         "fruit %d: no positive heat-transfer coefficient", f->id);
	b->volume = V;
	b->area = A;
	b->h_mean = h;
	b->mass_total = f->mass > 0 ? f->mass : o->rho * V;
	b->cap_total = b->mass_total * o->cp;
	b->R = cbrt(3 * V / (4 * FC_PI));
	*hm_mean = hm > 0 ? hm : 0;
	return FC_OK;
}

/* Vertex-centred finite volumes on [0, R]: node i at r = i dr, its volume
 * between the mid-points; node 0 is the centre, node N-1 the surface. The
 * surface exchanges over the fruit's actual area A with its mean h (so that
 * the lumped limit, Bi -> 0, is exact for any shape). */
fc_status fc_cool_body_radial(const fc_cool_opts *o, const fc_cool_fruit *f,
                              fc_cool_body *b)
{
	memset(b, 0, sizeof *b);
	double hm;
	FC_TRY(fruit_sizes(o, f, b, &hm));
	int N = o->radial_nodes;
	FC_CHECK(N >= 3, FC_ERR_ARG, "radial_nodes must be >= 3");
	FC_TRY(alloc_nodes(b, N, 1));
	FC_CALLOC(b->g_r, N - 1);
	double R = b->R, dr = R / (N - 1), Vs = 4.0 / 3.0 * FC_PI * R * R * R;
	for (int i = 0; i < N; i++) {
		double lo = i == 0 ? 0 : (i - 0.5) * dr;
		double hi = i == N - 1 ? R : (i + 0.5) * dr;
		double v = 4.0 / 3.0 * FC_PI * (hi * hi * hi - lo * lo * lo);
		b->cap[i] = b->cap_total * v / Vs;
		b->mass[i] = b->mass_total * v / Vs;
	}
	for (int i = 0; i < N - 1; i++) {
		double rf = (i + 0.5) * dr;
		b->g_r[i] = o->k * 4 * FC_PI * rf * rf / dr;
		b->diag0[i] += b->g_r[i];
		b->diag0[i + 1] += b->g_r[i];
	}
	b->s_node[0] = N - 1;
	b->s_area[0] = b->area;
	b->s_h[0] = b->h_mean;
	b->s_hm[0] = hm;
	b->s_d[0] = 0;
	b->ncore = 1;
	b->core[0] = 0;
	b->core_w[0] = 1;
	return FC_OK;
}

/* The voxels of the fruit: cubes of side hv whose centres lie inside the
 * star-shaped surface (radial look-up table about the centre), the grid
 * symmetric about the centre so that the centre is a corner of 8 voxels.
 * Capacities are scaled so that the voxels hold the fruit's mass. Each
 * surface triangle couples to the inner voxel nearest below it through the
 * conductance A / (1/h + d/k), d the normal distance from the voxel centre
 * to the triangle's plane. */
fc_status fc_cool_body_voxel(const fc_cool_opts *o, const fc_cool_fruit *f,
                             fc_cool_body *b)
{
	memset(b, 0, sizeof *b);
	FC_CHECK(f->mesh && f->mesh->nt > 0, FC_ERR_ARG,
	         "fruit %d: the voxel model needs the fruit's surface mesh",
	         f->id);
	FC_CHECK(f->ntri == 0 || f->ntri == f->mesh->nt, FC_ERR_ARG,
	         "fruit %d: ntri (%d) differs from the mesh's triangles (%d)",
	         f->id, f->ntri, f->mesh->nt);
	double hm;
	FC_TRY(fruit_sizes(o, f, b, &hm));
	const fc_mesh *m = f->mesh;
	int nt = m->nt;
	fc_vec3 lo, hi, c = f->centre;
	fc_mesh_bounds(m, &lo, &hi);
	double L = hi.x - lo.x;
	if (hi.y - lo.y > L)
		L = hi.y - lo.y;
	if (hi.z - lo.z > L)
		L = hi.z - lo.z;
	double hv = L / o->voxel_n;
	int nh[3];
	for (int a = 0; a < 3; a++) {
		double e1 = fc_v3_get(c, a) - fc_v3_get(lo, a);
		double e2 = fc_v3_get(hi, a) - fc_v3_get(c, a);
		FC_CHECK(e1 > 0 && e2 > 0, FC_ERR_ARG,
		         "fruit %d: the centre is outside the mesh's bounds",
		         f->id);
		nh[a] = (int)ceil((e1 > e2 ? e1 : e2) / hv) + 1;
	}
	int nx = 2 * nh[0], ny = 2 * nh[1], nz = 2 * nh[2];
	size_t ncell = (size_t)nx * ny * nz;
	fc_radial_lut *lut = NULL;
	int *map = NULL;
	double *phi = NULL;
	fc_vec3 *cen = NULL;
	fc_status st = FC_OK;
	FC_TRY_GOTO(st, fc_radial_lut_from_mesh(m, c, 24, "fruit", &lut), out);
	map = fc_malloc(ncell, sizeof *map);
	FC_CHECK_GOTO(st, map, FC_ERR_NOMEM, out, "out of memory (voxels)");
	/* volume fraction and centroid of each cell: 1 deep inside, 0 far
	 * outside, sampled on SUB^3 points near the surface */
	enum { SUB = 4 };
	phi = fc_calloc(ncell, sizeof *phi);
	cen = fc_calloc(ncell, sizeof *cen);
	FC_CHECK_GOTO(st, phi && cen, FC_ERR_NOMEM, out, "out of memory (voxels)");
	double margin = 1.5 * hv, vol = 0;
	int count = 0;
	for (int k = 0; k < nz; k++)
		for (int j = 0; j < ny; j++)
			for (int i = 0; i < nx; i++) {
				fc_vec3 x = fc_v3((i - nh[0] + 0.5) * hv,
				                  (j - nh[1] + 0.5) * hv,
				                  (k - nh[2] + 0.5) * hv);
				double r = fc_radial_lut_eval(lut, x, NULL);
				double dx = fc_v3_norm(x);
				size_t id = ((size_t)k * ny + j) * nx + i;
				cen[id] = x;
				if (dx < r - margin) {
					phi[id] = 1;
				} else if (dx < r + margin) {
					int in = 0;
					fc_vec3 sc = fc_v3(0, 0, 0);
					for (int c3 = 0; c3 < SUB * SUB * SUB; c3++) {
						fc_vec3 y = fc_v3_add(x, fc_v3(
							((c3 % SUB) + 0.5) / SUB - 0.5,
							((c3 / SUB % SUB) + 0.5) / SUB - 0.5,
							((c3 / (SUB * SUB)) + 0.5) / SUB - 0.5));
						y = fc_v3_add(x, fc_v3_scale(fc_v3_sub(y, x), hv));
						if (fc_v3_norm(y) < fc_radial_lut_eval(lut, y, NULL)) {
							in++;
							sc = fc_v3_add(sc, y);
						}
					}
					phi[id] = (double)in / (SUB * SUB * SUB);
					if (in)
						cen[id] = fc_v3_scale(sc, 1.0 / in);
				}
				/* slivers are dropped: their triangles go to a
				 * neighbour and their mass to the rescaling below */
				map[id] = phi[id] >= 0.05 ? count++ : -1;
				if (map[id] >= 0)
					vol += phi[id];
			}
	FC_CHECK_GOTO(st, count >= 8, FC_ERR_ARG, out,
	              "fruit %d: only %d voxels inside; raise voxel_n", f->id,
	              count);
	FC_TRY_GOTO(st, alloc_nodes(b, count, nt), out);
	b->nbr = fc_malloc((size_t)6 * count, sizeof *b->nbr);
	b->nbr_g = fc_malloc((size_t)6 * count, sizeof *b->nbr_g);
	b->r = fc_malloc((size_t)count, sizeof(double));
	b->z = fc_malloc((size_t)count, sizeof(double));
	b->p = fc_malloc((size_t)count, sizeof(double));
	b->q = fc_malloc((size_t)count, sizeof(double));
	FC_CHECK_GOTO(st, b->nbr && b->nbr_g && b->r && b->z && b->p && b->q,
	              FC_ERR_NOMEM, out, "out of memory (voxels)");
	for (int k = 0; k < nz; k++)
		for (int j = 0; j < ny; j++)
			for (int i = 0; i < nx; i++) {
				size_t id = ((size_t)k * ny + j) * nx + i;
				int v = map[id];
				if (v < 0)
					continue;
				size_t sx = 1, sy = (size_t)nx, sz = (size_t)nx * ny;
				size_t nid[6] = {id - sx, id + sx, id - sy,
				                 id + sy, id - sz, id + sz};
				int ok[6] = {i > 0, i < nx - 1, j > 0,
				             j < ny - 1, k > 0, k < nz - 1};
				for (int q = 0; q < 6; q++) {
					int u = ok[q] ? map[nid[q]] : -1;
					double ap = 1;
					if (u >= 0 && (phi[id] < 1 || phi[nid[q]] < 1)) {
						/* open fraction of the shared face */
						fc_vec3 x0 = fc_v3((i - nh[0] + 0.5) * hv,
						                   (j - nh[1] + 0.5) * hv,
						                   (k - nh[2] + 0.5) * hv);
						int ax = q / 2, sg = q % 2 ? 1 : -1, in = 0;
						for (int c2 = 0; c2 < SUB * SUB; c2++) {
							double sa = ((c2 % SUB) + 0.5) / SUB - 0.5;
							double sb = ((c2 / SUB) + 0.5) / SUB - 0.5;
							fc_vec3 y = x0;
							fc_v3_set(&y, ax, fc_v3_get(y, ax) + 0.5 * sg * hv);
							fc_v3_set(&y, (ax + 1) % 3,
							          fc_v3_get(y, (ax + 1) % 3) + sa * hv);
							fc_v3_set(&y, (ax + 2) % 3,
							          fc_v3_get(y, (ax + 2) % 3) + sb * hv);
							in += fc_v3_norm(y) <
							      fc_radial_lut_eval(lut, y, NULL);
						}
						ap = (double)in / (SUB * SUB);
						if (ap < 1.0 / (SUB * SUB))
							ap = 0.5 / (SUB * SUB);
					}
					/* distance between the centroids along the axis */
					double dist = hv;
					if (u >= 0) {
						dist = fabs(fc_v3_get(cen[nid[q]], q / 2) -
						            fc_v3_get(cen[id], q / 2));
						if (dist < 0.5 * hv)
							dist = 0.5 * hv;
					}
					b->nbr[6 * v + q] = u;
					b->nbr_g[6 * v + q] =
						u >= 0 ? o->k * hv * hv * ap / dist : 0;
					b->diag0[v] += b->nbr_g[6 * v + q];
				}
				b->cap[v] = b->cap_total * phi[id] / vol;
				b->mass[v] = b->mass_total * phi[id] / vol;
			}
	/* surface elements */
	for (int t = 0; t < nt; t++) {
		double a;
		fc_vec3 tc, tn;
		tri_geom(m, t, &a, &tc, &tn);
		if (f->tri_area)
			a = f->tri_area[t];
		if (f->tri_centre)
			tc = f->tri_centre[t];
		if (f->tri_normal)
			tn = f->tri_normal[t];
		fc_vec3 pin = fc_v3_sub(fc_v3_axpy(tc, -0.25 * hv, tn), c);
		int ci = (int)floor(pin.x / hv) + nh[0];
		int cj = (int)floor(pin.y / hv) + nh[1];
		int ck = (int)floor(pin.z / hv) + nh[2];
		int best = -1;
		double bd = 1e300;
		fc_vec3 bx = c;
		for (int w = 0; w <= 3 && best < 0; w++)
			for (int dk = -w; dk <= w; dk++)
				for (int dj = -w; dj <= w; dj++)
					for (int di = -w; di <= w; di++) {
						int ii = ci + di, jj = cj + dj,
						    kk = ck + dk;
						if (ii < 0 || jj < 0 || kk < 0 ||
						    ii >= nx || jj >= ny || kk >= nz)
							continue;
						size_t cid = ((size_t)kk * ny + jj) * nx + ii;
						int v = map[cid];
						if (v < 0)
							continue;
						fc_vec3 x = fc_v3_add(c, cen[cid]);
						double dd = fc_v3_norm2(fc_v3_sub(x, tc));
						if (dd < bd) {
							bd = dd;
							best = v;
							bx = x;
						}
					}
		FC_CHECK_GOTO(st, best >= 0, FC_ERR_INTERNAL, out,
		              "fruit %d: triangle %d has no voxel below it",
		              f->id, t);
		double d = fc_v3_dot(fc_v3_sub(tc, bx), tn);
		b->s_node[t] = best;
		b->s_area[t] = a;
		b->s_h[t] = f->tri_h ? f->tri_h[t] : b->h_mean;
		b->s_hm[t] = f->tri_hm ? f->tri_hm[t] : hm;
		b->s_d[t] = d > 0 ? d : 0;
	}
	/* core: the 8 voxels around the centre that are inside */
	b->ncore = 0;
	for (int q = 0; q < 8; q++) {
		int ii = nh[0] - 1 + (q & 1), jj = nh[1] - 1 + ((q >> 1) & 1),
		    kk = nh[2] - 1 + ((q >> 2) & 1);
		int v = map[((size_t)kk * ny + jj) * nx + ii];
		if (v >= 0)
			b->core[b->ncore++] = v;
	}
	FC_CHECK_GOTO(st, b->ncore > 0, FC_ERR_ARG, out,
	              "fruit %d: its centre is not inside its voxels", f->id);
	for (int q = 0; q < b->ncore; q++)
		b->core_w[q] = 1.0 / b->ncore;
out:
	fc_free(map);
	fc_free(phi);
	fc_free(cen);
	fc_radial_lut_destroy(&lut);
	if (st != FC_OK)
		fc_cool_body_free(b);
	return st;
}
