/* Radial lookup tables: a cube map of r(u) with bicubic Hermite
 * interpolation.
 *
 * Face f = 2a + (x_a < 0) covers the directions whose largest component is
 * along axis a; its coordinates are s = x_b / |x_a|, t = x_c / |x_a| with
 * b = a+1, c = a+2 (mod 3), on n x n cells of size h = 2/n. Nodes store r
 * and its derivatives r_s, r_t, r_st by fourth-order central differences
 * of r sampled on the face extended by two ghost rings (the extension is
 * still a valid set of directions), so the interpolant is C1 inside a face,
 * continuous across faces, and fourth-order accurate for smooth r.
 */
#include "shape/shape_impl.h"

#include <math.h>
#include <string.h>

#define G 2 /* ghost rings */

static fc_vec3 face_dir(int f, double s, double t)
{
	int a = f / 2, b = (a + 1) % 3, c = (a + 2) % 3;
	fc_vec3 u = fc_v3(0, 0, 0);
	fc_v3_set(&u, a, (f & 1) ? -1.0 : 1.0);
	fc_v3_set(&u, b, s);
	fc_v3_set(&u, c, t);
	return fc_v3_normalize(u);
}

fc_status fc_radial_lut_create(int n, fc_radial_fn fn, void *user,
                               fc_radial_lut **out)
{
	*out = NULL;
	FC_CHECK(n >= 4 && n <= 1024, FC_ERR_ARG,
	         "radial table size %d outside [4, 1024]", n);
	const int ne = n + 1 + 2 * G; /* nodes per edge, ghosts included */
	const double h = 2.0 / n;
	fc_radial_lut *l;
	FC_CALLOC(l, 1);
	l->n = n;
	l->val = fc_malloc((size_t)6 * (n + 1) * (n + 1) * 4, sizeof *l->val);
	double *raw = fc_malloc((size_t)6 * ne * ne, sizeof *raw);
	if (!l->val || !raw) {
		fc_free(raw);
		fc_radial_lut_destroy(&l);
		return FC_FAIL(FC_ERR_NOMEM, "out of memory for a radial table");
	}
	int bad = 0;
#pragma omp parallel for schedule(static) reduction(| : bad)
	for (int f = 0; f < 6; f++)
		for (int j = 0; j < ne; j++)
			for (int i = 0; i < ne; i++) {
				double s = -1.0 + (i - G) * h, t = -1.0 + (j - G) * h;
				double r = fn(user, face_dir(f, s, t));
				raw[((size_t)f * ne + j) * ne + i] = r;
				bad |= !(r > 0) || !isfinite(r);
			}
	if (bad) {
		fc_free(raw);
		fc_radial_lut_destroy(&l);
		return FC_FAIL(FC_ERR_ARG,
		               "radial function is not positive and finite in "
		               "every direction");
	}
	double rmin = INFINITY, rmax = 0;
	for (int f = 0; f < 6; f++) {
		const double *R = raw + (size_t)f * ne * ne;
#define RAW(ii, jj) R[(size_t)((jj) + G) * ne + (ii) + G]
		for (int j = 0; j <= n; j++)
			for (int i = 0; i <= n; i++) {
				/* fourth-order central differences */
				double rs = (-RAW(i + 2, j) + 8 * RAW(i + 1, j) -
				             8 * RAW(i - 1, j) + RAW(i - 2, j)) /
				            (12 * h);
				double rt = (-RAW(i, j + 2) + 8 * RAW(i, j + 1) -
				             8 * RAW(i, j - 1) + RAW(i, j - 2)) /
				            (12 * h);
				double ds[5];
				for (int k = -2; k <= 2; k++)
					ds[k + 2] = (-RAW(i + 2, j + k) +
					             8 * RAW(i + 1, j + k) -
					             8 * RAW(i - 1, j + k) +
					             RAW(i - 2, j + k)) /
					            (12 * h);
				double rst = (-ds[4] + 8 * ds[3] - 8 * ds[1] + ds[0]) /
				             (12 * h);
				double *v = l->val +
				           (((size_t)f * (n + 1) + j) * (n + 1) + i) * 4;
				v[0] = RAW(i, j);
				v[1] = rs;
				v[2] = rt;
				v[3] = rst;
				rmin = fmin(rmin, RAW(i, j));
				rmax = fmax(rmax, RAW(i, j));
			}
#undef RAW
	}
	fc_free(raw);
	l->r_min = rmin;
	l->r_max = rmax;
	*out = l;
	return FC_OK;
}

fc_status fc_radial_lut_from_shape(const fc_shape *s, int n,
                                   fc_radial_lut **out)
{
	return fc_radial_lut_create(n, fc_shape_radius_fn, (void *)s, out);
}

typedef struct mesh_ray {
	fc_bvh *bvh;
	fc_vec3 c;
	int bad; /* rays that did not leave exactly once */
} mesh_ray;

static double mesh_ray_fn(void *user, fc_vec3 u)
{
	mesh_ray *m = user;
	fc_ray_hit h[4];
	int nh = 0;
	fc_bvh_ray_all(m->bvh, m->c, u, 0.0, h, 4, &nh);
	if (nh != 1 || h[0].entering) {
#pragma omp atomic
		m->bad++;
		return NAN;
	}
	return h[0].t;
}

fc_status fc_radial_lut_from_mesh(const fc_mesh *m, fc_vec3 centre, int n,
                                  const char *name, fc_radial_lut **out)
{
	*out = NULL;
	FC_TRY(fc_mesh_require_closed(m, name));
	mesh_ray mr = {NULL, centre, 0};
	FC_TRY(fc_bvh_create(m, &mr.bvh));
	fc_status st = fc_radial_lut_create(n, mesh_ray_fn, &mr, out);
	fc_bvh_destroy(&mr.bvh);
	if (st != FC_OK && mr.bad) {
		fc_error_clear();
		return FC_FAIL(FC_ERR_ARG,
		               "%s: not star-shaped about (%g, %g, %g): %d ray(s) "
		               "cross the surface more than once or not at all",
		               name, centre.x, centre.y, centre.z, mr.bad);
	}
	FC_TRY(st);
	return FC_OK;
}

void fc_radial_lut_destroy(fc_radial_lut **l)
{
	if (!l || !*l)
		return;
	fc_free((*l)->val);
	fc_free(*l);
	*l = NULL;
}

double fc_radial_lut_eval(const fc_radial_lut *l, fc_vec3 x, fc_vec3 *grad)
{
	double ax = fabs(x.x), ay = fabs(x.y), az = fabs(x.z);
	int a = ax >= ay ? (ax >= az ? 0 : 2) : (ay >= az ? 1 : 2);
	int b = (a + 1) % 3, c = (a + 2) % 3;
	double xa = fc_v3_get(x, a), xb = fc_v3_get(x, b), xc = fc_v3_get(x, c);
	double na = fabs(xa);
	int f = 2 * a + (xa < 0);
	double s = xb / na, t = xc / na;
	const int n = l->n;
	const double h = 2.0 / n;
	double gs = (s + 1.0) / h, gt = (t + 1.0) / h;
	int i = (int)floor(gs), j = (int)floor(gt);
	i = i < 0 ? 0 : (i > n - 1 ? n - 1 : i);
	j = j < 0 ? 0 : (j > n - 1 ? n - 1 : j);
	double p = gs - i, q = gt - j;
	/* Hermite basis on [0,1]: value weights h0, h1 and slope weights
	 * g0, g1 (times h), with their derivatives. */
	double p2 = p * p, p3 = p2 * p, q2 = q * q, q3 = q2 * q;
	double hp[2] = {2 * p3 - 3 * p2 + 1, -2 * p3 + 3 * p2};
	double gp[2] = {(p3 - 2 * p2 + p) * h, (p3 - p2) * h};
	double dhp[2] = {(6 * p2 - 6 * p) / h, (-6 * p2 + 6 * p) / h};
	double dgp[2] = {3 * p2 - 4 * p + 1, 3 * p2 - 2 * p};
	double hq[2] = {2 * q3 - 3 * q2 + 1, -2 * q3 + 3 * q2};
	double gq[2] = {(q3 - 2 * q2 + q) * h, (q3 - q2) * h};
	double dhq[2] = {(6 * q2 - 6 * q) / h, (-6 * q2 + 6 * q) / h};
	double dgq[2] = {3 * q2 - 4 * q + 1, 3 * q2 - 2 * q};
	double r = 0, rs = 0, rt = 0;
	for (int dj = 0; dj < 2; dj++)
		for (int di = 0; di < 2; di++) {
			const double *v =
				l->val +
				(((size_t)f * (n + 1) + j + dj) * (n + 1) + i + di) * 4;
			double v0 = v[0], v1 = v[1], v2 = v[2], v3 = v[3];
			r += hp[di] * hq[dj] * v0 + gp[di] * hq[dj] * v1 +
			     hp[di] * gq[dj] * v2 + gp[di] * gq[dj] * v3;
			if (grad) {
				rs += dhp[di] * hq[dj] * v0 + dgp[di] * hq[dj] * v1 +
				      dhp[di] * gq[dj] * v2 + dgp[di] * gq[dj] * v3;
				rt += hp[di] * dhq[dj] * v0 + gp[di] * dhq[dj] * v1 +
				      hp[di] * dgq[dj] * v2 + gp[di] * dgq[dj] * v3;
			}
		}
	if (grad) {
		/* grad s = (e_b - s sign(x_a) e_a) / |x_a|, likewise t. */
		double sg = xa < 0 ? -1.0 : 1.0;
		fc_vec3 g = fc_v3(0, 0, 0);
		fc_v3_set(&g, a, -(rs * s + rt * t) * sg / na);
		fc_v3_set(&g, b, rs / na);
		fc_v3_set(&g, c, rt / na);
		*grad = g;
	}
	return r;
}
