/* Radial signatures of meshes, shape frames, fitting scans, shape metrics. */
#include "shape/shape_impl.h"

#include <math.h>
#include <string.h>
#include <strings.h>

#include "fruitcool/params.h"

fc_status fc_shape_signature(const fc_mesh *m, fc_vec3 centre,
                             const fc_vec3 *dirs, int n, double *r,
                             const char *name)
{
	fc_bvh *b;
	FC_TRY(fc_bvh_create(m, &b));
	/* Rays are independent: run them in parallel, keep the first bad one
	 * (lowest index) so that the message does not depend on threads. */
	int bad = n, bad_hits = 0;
#pragma omp parallel for schedule(static)
	for (int i = 0; i < n; i++) {
		fc_ray_hit hits[8];
		int nh = 0;
		fc_bvh_ray_all(b, centre, dirs[i], 0.0, hits, 8, &nh);
		if (nh == 1 && !hits[0].entering) {
			r[i] = hits[0].t;
			continue;
		}
		r[i] = NAN;
#pragma omp critical(fc_signature_bad)
		if (i < bad) {
			bad = i;
			bad_hits = nh;
		}
	}
	fc_bvh_destroy(&b);
	if (bad < n) {
		fc_vec3 u = dirs[bad];
		double th = acos(fmax(-1.0, fmin(1.0, u.z))) * 180 / FC_PI;
		double ph = atan2(u.y, u.x) * 180 / FC_PI;
		if (bad_hits == 0)
			return FC_FAIL(FC_ERR_ARG,
			               "%s: the ray from the centre at theta %.1f, "
			               "phi %.1f deg does not meet the surface: the "
			               "mesh is open or the centre is outside it",
			               name, th, ph);
		return FC_FAIL(FC_ERR_ARG,
		               "%s: not star-shaped about its centroid: the ray at "
		               "theta %.1f, phi %.1f deg crosses the surface %d "
		               "times",
		               name, th, ph, bad_hits);
	}
	return FC_OK;
}

/* Sum of all monomials of degree 4 in a, b, c (complete homogeneous). */
static double h4(double a, double b, double c)
{
	double s = 0;
	const double v[3] = {a, b, c};
	for (int i = 0; i < 3; i++)
		for (int j = i; j < 3; j++)
			for (int k = j; k < 3; k++)
				for (int l = k; l < 3; l++)
					s += v[i] * v[j] * v[k] * v[l];
	return s;
}

double fc_mesh_third_moment(const fc_mesh *m, fc_vec3 c, fc_vec3 e)
{
	/* \int_V w^3 dV = (1/4) \oint w^4 (n.e) dA with w = (x - c).e, and
	 * \int_T w^4 dA = (A/15) h4(w0, w1, w2) for w linear on the triangle. */
	double s = 0;
	for (int t = 0; t < m->nt; t++) {
		fc_vec3 p0 = m->v[m->t[3 * t]], p1 = m->v[m->t[3 * t + 1]],
		        p2 = m->v[m->t[3 * t + 2]];
		fc_vec3 nA = fc_v3_scale(
			fc_v3_cross(fc_v3_sub(p1, p0), fc_v3_sub(p2, p0)), 0.5);
		double w0 = fc_v3_dot(fc_v3_sub(p0, c), e);
		double w1 = fc_v3_dot(fc_v3_sub(p1, c), e);
		double w2 = fc_v3_dot(fc_v3_sub(p2, c), e);
		s += fc_v3_dot(nA, e) * h4(w0, w1, w2) / 15.0;
	}
	return s / 4.0;
}

static fc_vec3 col(const fc_mat3 *a, int j)
{
	return fc_v3(a->m[0][j], a->m[1][j], a->m[2][j]);
}

static void set_frame(fc_mat3 *f, fc_vec3 x, fc_vec3 y, fc_vec3 z)
{
	const fc_vec3 c[3] = {x, y, z};
	for (int j = 0; j < 3; j++) {
		f->m[0][j] = c[j].x;
		f->m[1][j] = c[j].y;
		f->m[2][j] = c[j].z;
	}
}

fc_status fc_shape_frame(const fc_mesh *m, const fc_shape_fit_opts *o,
                         fc_vec3 *centroid, fc_mat3 *frame)
{
	fc_mass_props mp;
	FC_TRY(fc_mesh_mass_props(m, &mp));
	FC_CHECK(mp.volume > 0, FC_ERR_ARG,
	         "mesh encloses a negative volume: it is inside out");
	*centroid = mp.centroid;
	if (o->orient == FC_ORIENT_NONE) {
		*frame = fc_m3_identity();
		return FC_OK;
	}
	double ev[3];
	fc_mat3 evec;
	fc_m3_sym_eigen(&mp.inertia, ev, &evec);
	fc_vec3 x, z;
	if (o->orient == FC_ORIENT_AXIS) {
		z = fc_v3_normalize(o->axis);
		FC_CHECK(fc_v3_norm(z) > 0.5, FC_ERR_ARG,
		         "the stem-calyx axis must not be zero");
		/* x: the principal axis most perpendicular to z, made exactly
		 * perpendicular. */
		int best = 0;
		double bd = 2;
		for (int j = 0; j < 3; j++) {
			double d = fabs(fc_v3_dot(col(&evec, j), z));
			if (d < bd - 1e-12) {
				bd = d;
				best = j;
			}
		}
		x = col(&evec, best);
		x = fc_v3_normalize(fc_v3_axpy(x, -fc_v3_dot(x, z), z));
	} else {
		/* The axis of near-symmetry is the one whose moment stands
		 * apart: the largest for an oblate fruit, the smallest for an
		 * elongated one. */
		if (ev[2] - ev[1] >= ev[1] - ev[0]) {
			z = col(&evec, 2);
			x = col(&evec, 0);
		} else {
			z = col(&evec, 0);
			x = col(&evec, 1);
		}
		if (fc_mesh_third_moment(m, mp.centroid, z) > 0)
			z = fc_v3_scale(z, -1);
	}
	if (fc_mesh_third_moment(m, mp.centroid, x) < 0)
		x = fc_v3_scale(x, -1);
	fc_vec3 y = fc_v3_cross(z, x);
	set_frame(frame, x, y, z);
	return FC_OK;
}

fc_shape_fit_opts fc_shape_fit_opts_default(void)
{
	fc_params p;
	fc_params_default(&p);
	fc_shape_fit_opts o;
	memset(&o, 0, sizeof o);
	o.degree = (int)p.shape.degree;
	o.directions = (int)p.shape.directions;
	o.orient = FC_ORIENT_PRINCIPAL;
	o.axis = fc_v3(0, 0, 1);
	return o;
}

/* x -> F^T (x - c): mesh coordinates into the shape frame. */
static void to_frame(fc_mesh *m, fc_vec3 c, const fc_mat3 *f)
{
	for (int i = 0; i < m->nv; i++)
		m->v[i] = fc_m3_tmul_v(f, fc_v3_sub(m->v[i], c));
}

fc_status fc_shape_fit_mesh(const fc_mesh *m, const fc_shape_fit_opts *o,
                            const char *name, fc_shape **out,
                            fc_shape_fit_stats *st)
{
	*out = NULL;
	const int nc = fc_sh_count(o->degree);
	FC_CHECK(o->degree >= 0 && o->degree <= FC_SH_MAX_DEGREE, FC_ERR_ARG,
	         "%s: degree %d outside [0, %d]", name, o->degree,
	         FC_SH_MAX_DEGREE);
	FC_CHECK(o->directions >= nc, FC_ERR_ARG,
	         "%s: %d directions cannot fit degree %d (needs >= %d)", name,
	         o->directions, o->degree, nc);
	fc_status s = fc_mesh_require_closed(m, name);
	FC_TRY(s);

	fc_vec3 c;
	fc_mat3 f;
	s = fc_shape_frame(m, o, &c, &f);
	if (s != FC_OK) {
		fc_error_prefix("%s: ", name);
		FC_TRY(s);
	}
	fc_vec3 origin = o->keep_origin ? fc_v3(0, 0, 0) : c;

	fc_mesh *w = NULL;
	fc_vec3 *dirs = NULL;
	double *r = NULL, *y = NULL;
	fc_shape *sh = NULL;
	fc_status stt = FC_OK;
	FC_TRY_GOTO(stt, fc_mesh_copy(m, &w), done);
	to_frame(w, origin, &f);
	dirs = fc_malloc((size_t)o->directions, sizeof *dirs);
	r = fc_malloc((size_t)o->directions, sizeof *r);
	y = fc_malloc((size_t)nc, sizeof *y);
	FC_CHECK_GOTO(stt, dirs && r && y, FC_ERR_NOMEM, done, "out of memory");
	fc_sphere_fibonacci(o->directions, dirs);
	FC_TRY_GOTO(stt,
	            fc_shape_signature(w, fc_v3(0, 0, 0), dirs, o->directions,
	                               r, name),
	            done);
	FC_TRY_GOTO(stt, fc_shape_create(o->degree, &sh), done);
	FC_TRY_GOTO(stt, fc_sh_fit(o->degree, dirs, o->directions, r, 1, sh->coef),
	            done);
	if (st) {
		double ss = 0, mx = 0, rmax = 0;
		for (int i = 0; i < o->directions; i++) {
			double e = fc_shape_radius(sh, dirs[i]) - r[i];
			ss += e * e;
			mx = fmax(mx, fabs(e));
			rmax = fmax(rmax, r[i]);
		}
		fc_mass_props mp;
		FC_TRY_GOTO(stt, fc_mesh_mass_props(m, &mp), done);
		st->rms_error = sqrt(ss / o->directions);
		st->max_error = mx;
		st->r_max = rmax;
		st->volume_mesh = mp.volume;
		st->volume_fit = fc_shape_volume(sh);
		st->centroid = c;
		st->frame = f;
	}
	*out = sh;
	sh = NULL;
done:
	fc_shape_destroy(&sh);
	fc_mesh_destroy(&w);
	fc_free(dirs);
	fc_free(r);
	fc_free(y);
	return stt;
}

/* ---------------------------------------------------------------- metrics */

void fc_mesh_calipers(const fc_mesh *m, double *height, double *width)
{
	double zlo = INFINITY, zhi = -INFINITY;
	for (int i = 0; i < m->nv; i++) {
		zlo = fmin(zlo, m->v[i].z);
		zhi = fmax(zhi, m->v[i].z);
	}
	/* Widest caliper over 180 directions in the equatorial plane (1 deg
	 * steps: the cosine error of the maximum is below 4e-5). */
	double wmax = 0;
	for (int k = 0; k < 180; k++) {
		double a = FC_PI * k / 180.0, ca = cos(a), sa = sin(a);
		double lo = INFINITY, hi = -INFINITY;
		for (int i = 0; i < m->nv; i++) {
			double p = ca * m->v[i].x + sa * m->v[i].y;
			lo = fmin(lo, p);
			hi = fmax(hi, p);
		}
		wmax = fmax(wmax, hi - lo);
	}
	*height = zhi - zlo;
	*width = wmax;
}

fc_status fc_shape_metrics_of_mesh(const fc_mesh *m, double density,
                                   fc_shape_metrics *out)
{
	memset(out, 0, sizeof *out);
	fc_mass_props mp;
	FC_TRY(fc_mesh_mass_props(m, &mp));
	FC_CHECK(mp.volume > 0, FC_ERR_ARG, "mesh volume %g is not positive",
	         mp.volume);
	out->volume = mp.volume;
	out->area = mp.area;
	out->centroid = mp.centroid;
	out->deq = cbrt(6.0 * mp.volume / FC_PI);
	out->dsauter = 6.0 * mp.volume / mp.area;
	out->area_per_volume = mp.area / mp.volume;
	out->mass = density * mp.volume;
	fc_mesh_calipers(m, &out->height, &out->width);
	out->aspect = out->height / out->width;
	double lo = INFINITY, hi = 0;
	for (int i = 0; i < m->nv; i++) {
		double r = fc_v3_norm(m->v[i]);
		lo = fmin(lo, r);
		hi = fmax(hi, r);
	}
	out->r_min = lo;
	out->r_max = hi;
	return FC_OK;
}

fc_status fc_equiv_parse(const char *s, fc_equiv *e)
{
	if (!strcasecmp(s, "volume"))
		*e = FC_EQUIV_VOLUME;
	else if (!strcasecmp(s, "sauter"))
		*e = FC_EQUIV_SAUTER;
	else
		return FC_FAIL(FC_ERR_ARG,
		               "equivalent sphere '%s': expected volume or sauter",
		               s);
	return FC_OK;
}

double fc_shape_equiv_radius(const fc_shape_metrics *mt, fc_equiv e)
{
	return 0.5 * (e == FC_EQUIV_SAUTER ? mt->dsauter : mt->deq);
}
