/* DEM narrow phase (the radial level set of docs/contact-method.md) and the
 * Hertz-Mindlin contact law. */
#include "dem/dem_impl.h"

#include <math.h>
#include <string.h>

/* Radius of body shape s at body-frame direction u, with the gradient of
 * x -> r(x/|x|) at x = r u when g is not NULL. */
static double shape_r(const dem_shape *s, fc_vec3 u, fc_vec3 *g)
{
	if (s->sphere) {
		if (g)
			*g = fc_v3(0, 0, 0);
		return s->radius;
	}
	double r = fc_radial_lut_eval(s->lut, u, g);
	if (g) /* the table's gradient is for |x| = 1: scale to |x| = r */
		*g = fc_v3_scale(*g, 1.0 / r);
	return r;
}

/* Outward unit normal of shape s at its surface point in direction u
 * (body frame), and that point. */
static fc_vec3 shape_surface(const dem_shape *s, fc_vec3 u, fc_vec3 *nrm)
{
	fc_vec3 g;
	double r = shape_r(s, u, &g);
	if (nrm)
		*nrm = fc_v3_normalize(fc_v3_sub(u, g));
	return fc_v3_scale(u, r);
}

double fc_dem_phi(const fc_dem *d, int i, fc_vec3 x, fc_vec3 *n)
{
	const dem_shape *s = &d->shape[d->sh[i]];
	fc_vec3 xb = fc_quat_rotate_inv(d->q[i], fc_v3_sub(x, d->x[i]));
	double rx = fc_v3_norm(xb);
	if (rx < 1e-12) {
		if (n)
			*n = fc_v3(0, 0, 1);
		return -s->r_min;
	}
	fc_vec3 u = fc_v3_scale(xb, 1.0 / rx);
	if (s->sphere) {
		if (n)
			*n = fc_quat_rotate(d->q[i], u);
		return rx - s->radius;
	}
	fc_vec3 g;
	double r = fc_radial_lut_eval(s->lut, xb, &g);
	/* F = |x| - r(x/|x|): grad F = u - grad r; phi = F / |grad F| */
	fc_vec3 gf = fc_v3_sub(u, g);
	double ng = fc_v3_norm(gf);
	if (n)
		*n = fc_quat_rotate(d->q[i], fc_v3_scale(gf, 1.0 / ng));
	return (rx - r) / ng;
}

int fc_dem_inside_body(const fc_dem *d, int i, fc_vec3 x)
{
	const dem_shape *s = &d->shape[d->sh[i]];
	fc_vec3 xb = fc_quat_rotate_inv(d->q[i], fc_v3_sub(x, d->x[i]));
	double rx = fc_v3_norm(xb);
	if (rx > s->r_max)
		return 0;
	if (rx < s->r_min)
		return 1;
	return rx < shape_r(s, xb, NULL);
}

/* ---------------------------------------------------------------- refinement */

/* Depth of body S's surface point in direction u (S's frame) inside body O:
 * -phi_O, with that point, O's outward normal there and S's normal. */
static double pair_depth(const fc_dem *d, int S, int O, fc_vec3 u, fc_vec3 *x,
                         fc_vec3 *nO, fc_vec3 *ns)
{
	const dem_shape *ss = &d->shape[d->sh[S]];
	fc_vec3 p = shape_surface(ss, u, ns);
	*x = fc_v3_add(d->x[S], fc_quat_rotate(d->q[S], p));
	return -fc_dem_phi(d, O, *x, nO);
}

typedef double (*depth_fn)(const fc_dem *d, int a, int o, fc_vec3 u);

static double pair_depth_fn(const fc_dem *d, int S, int O, fc_vec3 u)
{
	fc_vec3 x, n, ns;
	return pair_depth(d, S, O, u, &x, &n, &ns);
}

/* Newton ascent of a depth function D(u) on the unit sphere, from u: the
 * gradient and Hessian by central differences in a tangent basis (step
 * 1e-3 rad; the radial functions are smooth, in double precision), a
 * gradient step where the Hessian is not negative definite, steps capped
 * at 0.05 rad and kept only if they go deeper. The common-normal iteration
 * crawls along the ridge of an elongated overlap; this finishes the job. */
static fc_vec3 polish(const fc_dem *d, int a, int o, depth_fn f, fc_vec3 u)
{
	const double h = 1e-3;
	double D0 = f(d, a, o, u);
	for (int it = 0; it < 6; it++) {
		fc_vec3 t1 = fc_v3_normalize(fc_v3_cross(
			u, fabs(u.x) < 0.9 ? fc_v3(1, 0, 0) : fc_v3(0, 1, 0)));
		fc_vec3 t2 = fc_v3_cross(u, t1);
#define AT(p, q)                                                          \
	f(d, a, o,                                                        \
	  fc_v3_normalize(fc_v3_add(u, fc_v3_add(fc_v3_scale(t1, (p) * h), \
	                                         fc_v3_scale(t2, (q) * h)))))
		double dp0 = AT(1, 0), dm0 = AT(-1, 0), d0p = AT(0, 1), d0m = AT(0, -1);
		double dpp = AT(1, 1), dpm = AT(1, -1), dmp = AT(-1, 1), dmm = AT(-1, -1);
#undef AT
		double g1 = (dp0 - dm0) / (2 * h), g2 = (d0p - d0m) / (2 * h);
		double h11 = (dp0 - 2 * D0 + dm0) / (h * h);
		double h22 = (d0p - 2 * D0 + d0m) / (h * h);
		double h12 = (dpp - dpm - dmp + dmm) / (4 * h * h);
		double det = h11 * h22 - h12 * h12, s1, s2;
		if (h11 < 0 && det > 0) {
			s1 = -(h22 * g1 - h12 * g2) / det;
			s2 = -(-h12 * g1 + h11 * g2) / det;
		} else {
			double gn = hypot(g1, g2);
			if (!(gn > 0))
				break;
			s1 = 0.01 * g1 / gn;
			s2 = 0.01 * g2 / gn;
		}
		double sl = hypot(s1, s2);
		if (sl > 0.05) {
			s1 *= 0.05 / sl;
			s2 *= 0.05 / sl;
			sl = 0.05;
		}
		int moved = 0;
		for (int tr = 0; tr < 4 && !moved; tr++) {
			fc_vec3 u1 = fc_v3_normalize(fc_v3_add(
				u, fc_v3_add(fc_v3_scale(t1, s1), fc_v3_scale(t2, s2))));
			double D1 = f(d, a, o, u1);
			if (D1 > D0) {
				u = u1;
				D0 = D1;
				moved = 1;
			} else {
				s1 *= 0.25;
				s2 *= 0.25;
				sl *= 0.25;
			}
		}
		if (!moved || sl < DEM_REFINE_TOL)
			break;
	}
	return u;
}

/* Ascend to a local deepest point of S's surface inside O from direction
 * u, along the common normal (docs/contact-method.md 2.2 step 6), to
 * convergence: a step is kept only if it goes deeper, else halved. */
static void refine_pair(const fc_dem *d, int S, int O, fc_vec3 u,
                        dem_zone *z)
{
	const dem_shape *ss = &d->shape[d->sh[S]], *so = &d->shape[d->sh[O]];
	fc_vec3 x, nO, ns;
	double dep = pair_depth(d, S, O, u, &x, &nO, &ns);
	double w = so->r_eq / (ss->r_eq + so->r_eq);
	int converged = 0;
	for (int it = 0; it < DEM_REFINE_MAX && w > 1e-3; it++) {
		fc_vec3 target = fc_quat_rotate_inv(d->q[S], fc_v3_scale(nO, -1));
		fc_vec3 step = fc_v3_scale(fc_v3_sub(target, ns), w);
		if (fc_v3_norm2(step) < DEM_REFINE_TOL * DEM_REFINE_TOL) {
			converged = 1;
			break;
		}
		fc_vec3 u1 = fc_v3_normalize(fc_v3_add(u, step)), x1, n1, ns1;
		double d1 = pair_depth(d, S, O, u1, &x1, &n1, &ns1);
		if (d1 > dep) {
			u = u1;
			x = x1;
			dep = d1;
			nO = n1;
			ns = ns1;
		} else {
			w *= 0.5;
		}
	}
	/* the common normal found: a local deepest point; otherwise the
	 * iteration stalled (on a ridge), and Newton finishes */
	if (dep > 0 && !converged) {
		u = polish(d, S, O, pair_depth_fn, u);
		dep = pair_depth(d, S, O, u, &x, &nO, &ns);
	}
	/* one projection step onto O's surface: the first-order distance and
	 * the radial normal become those of the foot point (second order) */
	if (dep > 0) {
		fc_vec3 n1;
		double phi1 = fc_dem_phi(d, O, fc_v3_axpy(x, dep, nO), &n1);
		dep -= phi1;
		nO = n1;
	}
	z->side = 0;
	z->uw = u;
	z->depth = dep;
	z->n = nO; /* outward normal of O: the force on S acts along it */
	z->x = fc_v3_axpy(x, 0.5 * dep, nO);
	z->w = 1;
}

/* Cosine of the half-angle of the cone of A's directions whose nodes can
 * lie inside B's bounding sphere (docs/contact-method.md 2.2). */
static double cull_cos(double dist, double rmin, double rmax, double rb)
{
	double best = 1.0;
	double rs[3] = {rmin, rmax, dist > rb ? sqrt(dist * dist - rb * rb) : rmin};
	for (int k = 0; k < 3; k++) {
		double r = rs[k];
		if (r < rmin || r > rmax)
			continue;
		double c = (r * r + dist * dist - rb * rb) / (2 * r * dist);
		best = fmin(best, c);
	}
	return best < -1 ? -1 : best;
}

/* Nodes of S inside O (in S's frame, deepest first, at most max). */
static int penetrating_nodes(const fc_dem *d, dem_scratch *s, int S, int O,
                             fc_vec3 *u, double *dep, int max)
{
	const dem_shape *ss = &d->shape[d->sh[S]], *so = &d->shape[d->sh[O]];
	fc_vec3 e = fc_v3_sub(d->x[O], d->x[S]);
	double dist = fc_v3_norm(e);
	if (dist < 1e-12)
		return 0;
	(void)s;
	fc_vec3 eb = fc_quat_rotate_inv(d->q[S], fc_v3_scale(e, 1.0 / dist));
	double cc = cull_cos(dist, ss->r_min, ss->r_max, so->r_max);
	fc_mat3 R = fc_quat_to_mat3(d->q[S]);
	/* nodes are tested in O's frame: x_O = Q (c_S - c_O) + Q R_S p, with
	 * Q = R_O^T; the radial gap F = |x| - r(x/|x|) ranks them (its sign
	 * is that of the signed distance) and needs no gradient */
	fc_mat3 Ro = fc_quat_to_mat3(d->q[O]), Rt = fc_m3_transpose(&Ro);
	fc_mat3 M = fc_m3_mul(&Rt, &R);
	fc_vec3 off = fc_m3_mul_v(&Rt, fc_v3_sub(d->x[S], d->x[O]));
	double rb2 = so->r_max * so->r_max;
	int n = 0;
	for (int k = 0; k < ss->nn; k++) {
		if (fc_v3_dot(ss->node_u[k], eb) < cc)
			continue;
		fc_vec3 xo = fc_v3_add(off, fc_m3_mul_v(&M, ss->node[k]));
		double r2 = fc_v3_norm2(xo);
		if (r2 >= rb2)
			continue;
		double rx = sqrt(r2);
		double p = (so->sphere ? so->radius :
		            fc_radial_lut_eval(so->lut, xo, NULL)) - rx;
		if (p <= 0)
			continue;
		/* keep the deepest max, sorted */
		int at = n < max ? n : max;
		while (at > 0 && dep[at - 1] < p)
			at--;
		if (at >= max)
			continue;
		int last = n < max ? n : max - 1;
		for (int i = last; i > at; i--) {
			u[i] = u[i - 1];
			dep[i] = dep[i - 1];
		}
		u[at] = ss->node_u[k];
		dep[at] = p;
		if (n < max)
			n++;
	}
	return n;
}

static double smooth01(double t)
{
	if (t <= 0)
		return 0;
	if (t >= 1)
		return 1;
	return t * t * (3 - 2 * t);
}

/* Unit vector a fraction t of the way from a to b (normalised lerp). */
static fc_vec3 nlerp(fc_vec3 a, fc_vec3 b, double t)
{
	return fc_v3_normalize(fc_v3_add(fc_v3_scale(a, 1 - t), fc_v3_scale(b, t)));
}


/* Local maxima of the depth as contacts. Distinct refined maxima (closer
 * than DEM_SAME_MAX are one) are weighted so that the total contact force
 * is continuous in the motion:
 * - a maximum joined to a deeper one by a high saddle (small prominence,
 *   min of the depth along the path between them) is the same contact seen
 *   twice: its weight goes smoothly to 0 as the prominence vanishes, which
 *   is how maxima are born and die; two bumps keep their own contacts when
 *   the region between them starts to penetrate;
 * - two such maxima of nearly equal depth (within DEM_TIE of it) share the
 *   weight evenly, so that when their order flips the contact does not jump
 *   from one to the other. */
static int weigh_maxima(const fc_dem *d, int S, int O, depth_fn f, dem_zone *z,
                        int nz, dem_zone *out, int maxz)
{
	int nout = 0;
	for (;;) {
		int best = -1;
		for (int i = 0; i < nz; i++)
			if (z[i].depth > 0 && (best < 0 || z[i].depth > z[best].depth))
				best = i;
		if (best < 0 || nout == maxz)
			break;
		dem_zone c = z[best];
		z[best].depth = -1;
		int dup = 0;
		for (int k = 0; k < nout && !dup; k++)
			dup = fc_v3_norm2(fc_v3_sub(c.x, out[k].x)) <
			      DEM_SAME_MAX * DEM_SAME_MAX;
		if (dup)
			continue;
		c.w = 1;
		out[nout++] = c;
	}
	/* out[] is sorted deepest first. Affinity s_jk in [0, 1]: 1 when the
	 * saddle between j and k is as deep as the shallower of them (one
	 * contact), 0 when it is below half of it (two). Weight
	 * w_j = 1 / (1 + sum_k s_jk exp((d_k - d_j) / (DEM_TIE d))): a tight
	 * cluster of n equal maxima shares 1/n each, a deeper member takes it
	 * all, separate contacts keep 1, all continuously. */
	double aff[DEM_MAX_ZONES][DEM_MAX_ZONES];
	for (int j = 0; j < nout; j++)
		for (int i = 0; i < j; i++) {
			double dj = out[j].depth, sad = dj;
			for (int k = 1; k < 8; k++)
				sad = fmin(sad, f(d, S, O, nlerp(out[i].uw, out[j].uw,
				                                 k / 8.0)));
			aff[i][j] = aff[j][i] =
				1 - smooth01((dj - fmax(sad, 0.0)) / (0.5 * dj));
		}
	for (int j = 0; j < nout; j++) {
		double den = 1;
		for (int k = 0; k < nout; k++) {
			if (k == j || !(aff[j][k] > 0))
				continue;
			double dm = fmax(out[j].depth, out[k].depth);
			den += aff[j][k] *
			       exp(fmin(50.0, (out[k].depth - out[j].depth) / (DEM_TIE * dm)));
		}
		out[j].w = 1.0 / den;
	}
	int m = 0;
	for (int k = 0; k < nout; k++)
		if (out[k].w > 1e-3)
			out[m++] = out[k];
	return m;
}

/* History: the nearest old contact within tol gives its springs. */
static void inherit(dem_contact *c, const dem_contact *old, int nold, double tol)
{
	c->xi = c->mr = fc_v3(0, 0, 0);
	double best = tol * tol;
	for (int k = 0; k < nold; k++) {
		if (old[k].side != c->side)
			continue;
		double d2 = fc_v3_norm2(fc_v3_sub(old[k].x, c->x));
		if (d2 < best) {
			best = d2;
			c->xi = old[k].xi;
			c->mr = old[k].mr;
		}
	}
}

static void zone_to_contact(const dem_zone *z, dem_contact *c)
{
	memset(c, 0, sizeof *c);
	c->side = z->side;
	c->uw = z->uw;
	c->x = z->x;
	c->n = z->n;
	c->depth = z->depth;
	c->w = z->w;
}

/* Drop candidates within 1.5 node spacings of a deeper one: their ascent
 * leads to the same local maximum. Keeps the order deepest first. */
static int thin_candidates(fc_vec3 *u, double *dep, int n, int nn)
{
	/* sort by depth (insertion: n is small) */
	for (int i = 1; i < n; i++)
		for (int j = i; j > 0 && dep[j] > dep[j - 1]; j--) {
			fc_vec3 tu = u[j];
			u[j] = u[j - 1];
			u[j - 1] = tu;
			double td = dep[j];
			dep[j] = dep[j - 1];
			dep[j - 1] = td;
		}
	double sp = 1.5 * sqrt(4.0 * FC_PI / nn), cmin = cos(sp);
	int m = 0;
	for (int i = 0; i < n; i++) {
		int near = 0;
		for (int k = 0; k < m && !near; k++)
			near = fc_v3_dot(u[i], u[k]) > cmin;
		if (!near) {
			u[m] = u[i];
			dep[m] = dep[i];
			m++;
		}
	}
	return m;
}

/* A pair or body-wall item that does not touch keeps a "gap" record: a
 * lower bound on the clearance between the surfaces. Each step the bound
 * shrinks by how far the surfaces could have moved; only when it reaches
 * zero is the geometry computed again. */
#define GAP_SIDE 3

static int gap_record(dem_contact *out, double gap)
{
	memset(out, 0, sizeof *out);
	out->side = GAP_SIDE;
	out->depth = -gap;
	out->w = 0;
	return 1;
}

static double surface_motion(const fc_dem *d, int i)
{
	return (fc_v3_norm(d->v[i]) +
	        fc_v3_norm(fc_dem_omega(d, i)) * d->shape[d->sh[i]].r_max) * d->dt;
}

/* The clearance bound left from the last step, or -1 when the items must
 * be computed (no record, or the bound is used up). */
static double gap_left(const fc_dem *d, int a, int b, const dem_contact *old,
                       int nold)
{
	if (nold != 1 || old[0].side != GAP_SIDE)
		return -1;
	double g = -old[0].depth - surface_motion(d, a) -
	           (b >= 0 ? surface_motion(d, b) : 0);
	return g > 0 ? g : -1;
}

int fc_dem_pair_contacts(fc_dem *d, dem_scratch *s, int a, int b,
                         const dem_contact *old, int nold, int full,
                         dem_contact *out)
{
	const dem_shape *sa = &d->shape[d->sh[a]], *sb = &d->shape[d->sh[b]];
	const double tol = DEM_HIST_TOL;
	if (sa->sphere && sb->sphere) {
		fc_vec3 e = fc_v3_sub(d->x[a], d->x[b]);
		double dist = fc_v3_norm(e), depth = sa->radius + sb->radius - dist;
		if (depth <= 0 || dist < 1e-12)
			return 0;
		fc_vec3 n = fc_v3_scale(e, 1.0 / dist);
		memset(out, 0, sizeof *out);
		out->n = n;
		out->depth = depth;
		out->x = fc_v3_axpy(d->x[b], sb->radius - 0.5 * depth, n);
		out->w = 1;
		inherit(out, old, nold, tol);
		return 1;
	}
	double g = gap_left(d, a, b, old, nold);
	if (g > 0)
		return gap_record(out, g);
	int hist = nold > 0 && old[0].side != GAP_SIDE;
	/* candidates on a's surface: a's nodes inside b, b's nodes inside a
	 * (seen from a's centre), or last step's maxima */
	enum { NC = 3 * DEM_MAX_ZONES };
	fc_vec3 cu[2 * NC];
	double cd[2 * NC];
	int nc = 0;
	if (full || !hist) {
		/* the line of centres: an ascent from it finds the contact of
		 * convex-ish bodies even while the overlap is smaller than the
		 * node spacing */
		fc_vec3 e = fc_v3_sub(d->x[b], d->x[a]);
		cu[0] = fc_v3_normalize(fc_quat_rotate_inv(d->q[a], e));
		cd[0] = 0;
		nc = 1 + penetrating_nodes(d, s, a, b, cu + 1, cd + 1, NC - 1);
		fc_vec3 ub[NC];
		double db[NC];
		int nb = penetrating_nodes(d, s, b, a, ub, db, NC);
		for (int k = 0; k < nb; k++) {
			fc_vec3 y = fc_v3_add(d->x[b], fc_quat_rotate(
				d->q[b], shape_surface(sb, ub[k], NULL)));
			cd[nc] = db[k];
			cu[nc++] = fc_v3_normalize(
				fc_quat_rotate_inv(d->q[a], fc_v3_sub(y, d->x[a])));
		}
	}
	if (full || !hist)
		nc = thin_candidates(cu, cd, nc, sa->nn);
	/* last step's maxima always: a contact lives as long as it overlaps,
	 * even when no node happens to lie inside it */
	for (int k = 0; hist && k < nold && nc < 2 * NC; k++)
		cu[nc++] = old[k].uw;
	dem_zone z[2 * NC], m[DEM_MAX_ZONES];
	double deepest = -INFINITY;
	for (int k = 0; k < nc; k++) {
		refine_pair(d, a, b, cu[k], &z[k]);
		deepest = fmax(deepest, z[k].depth);
	}
	int nm = weigh_maxima(d, a, b, pair_depth_fn, z, nc, m, DEM_MAX_ZONES);
	/* apart: the first-order distance of the closest approach, halved
	 * for safety, bounds the clearance */
	if (nm == 0 && deepest < 0 && isfinite(deepest))
		return gap_record(out, -0.5 * deepest);
	for (int i = 0; i < nm; i++) {
		zone_to_contact(&m[i], &out[i]);
		inherit(&out[i], old, nold, tol);
	}
	return nm;
}

int fc_dem_pair_geometry(fc_dem *d, int a, int b, double *depth, fc_vec3 *n,
                         fc_vec3 *x)
{
	dem_contact c[DEM_MAX_ZONES];
	if (fc_dem_scratch_reserve(&d->scr[0], d->shape[d->sh[a]].nn +
	                                           d->shape[d->sh[b]].nn) != FC_OK)
		return -1;
	int k = fc_dem_pair_contacts(d, &d->scr[0], a, b, NULL, 0, 1, c);
	*depth = 0;
	if (k == 1 && c[0].side == GAP_SIDE)
		return 0;
	for (int i = 0; i < k; i++)
		if (c[i].depth > *depth) {
			*depth = c[i].depth;
			*n = c[i].n;
			*x = c[i].x;
		}
	return k;
}

/* ---------------------------------------------------------------- walls */

/* Is world point x over a hole of wall w? */
static int over_hole(const fc_dem *d, int w, fc_vec3 x)
{
	const fc_wall *wl = &d->pkg->wall[w];
	if (!wl->nholes)
		return 0;
	double u, v, dd;
	fc_wall_local(wl, x, &u, &v, &dd);
	return fc_wall_in_hole(wl, u, v);
}

/* Depth of a's surface point in direction u behind wall w's face (0 over a
 * hole: there is no board there). */
static double wall_depth(const fc_dem *d, int a, int w, fc_vec3 u, fc_vec3 *x,
                         fc_vec3 *ns)
{
	fc_vec3 n;
	double c;
	fc_dem_wall_plane(d, w, &n, &c);
	const dem_shape *s = &d->shape[d->sh[a]];
	*x = fc_v3_add(d->x[a], fc_quat_rotate(d->q[a], shape_surface(s, u, ns)));
	if (over_hole(d, w, *x))
		return 0;
	return c - fc_v3_dot(n, *x);
}

static double wall_depth_fn(const fc_dem *d, int a, int w, fc_vec3 u)
{
	fc_vec3 x, ns;
	return wall_depth(d, a, w, u, &x, &ns);
}

/* Ascend to the locally deepest point of body a behind the plane of wall w
 * (the support point in direction -n), staying off the holes. */
static void refine_wall(const fc_dem *d, int a, int w, fc_vec3 n, fc_vec3 u,
                        dem_zone *z)
{
	fc_vec3 m = fc_quat_rotate_inv(d->q[a], fc_v3_scale(n, -1)), ns, x;
	double dep = wall_depth(d, a, w, u, &x, &ns), st = 1.0;
	for (int it = 0; it < DEM_REFINE_MAX && st > 1e-3; it++) {
		fc_vec3 step = fc_v3_scale(fc_v3_sub(m, ns), st);
		if (fc_v3_norm2(step) < DEM_REFINE_TOL * DEM_REFINE_TOL)
			break;
		fc_vec3 u1 = fc_v3_normalize(fc_v3_add(u, step)), ns1, x1;
		double d1 = wall_depth(d, a, w, u1, &x1, &ns1);
		if (d1 > dep) {
			u = u1;
			x = x1;
			dep = d1;
			ns = ns1;
		} else {
			st *= 0.5;
		}
	}
	z->side = 0;
	z->uw = u;
	z->depth = dep;
	z->n = n;
	z->x = fc_v3_axpy(x, 0.5 * dep, n);
	z->w = 1;
}

int fc_dem_wall_contacts(fc_dem *d, dem_scratch *s, int a, int w,
                         const dem_contact *old, int nold, int full,
                         dem_contact *out)
{
	(void)s;
	fc_vec3 n;
	double c;
	if (!fc_dem_wall_plane(d, w, &n, &c))
		return 0;
	const dem_shape *sh = &d->shape[d->sh[a]];
	double h = fc_v3_dot(n, d->x[a]) - c;
	if (h > sh->r_max)
		return 0;
	const double tol = DEM_HIST_TOL;
	/* the lid moves: no clearance bounds for it */
	double g = w == FC_WALL_LID ? -1 : gap_left(d, a, -1, old, nold);
	if (g > 0)
		return gap_record(out, g);
	double clear = h - sh->r_max; /* < 0 here: the plane is within reach */
	enum { NC = 3 * DEM_MAX_ZONES };
	dem_zone z[NC + DEM_MAX_ZONES], m[DEM_MAX_ZONES];
	int nz = 0, nm = 0;
	if (sh->sphere) {
		fc_vec3 foot = fc_v3_axpy(d->x[a], -h, n);
		if (h < sh->radius && !over_hole(d, w, foot)) {
			m[0].side = 0;
			m[0].uw = fc_v3(0, 0, 0);
			m[0].depth = sh->radius - h;
			m[0].n = n;
			m[0].x = fc_v3_axpy(foot, 0.5 * m[0].depth, n);
			m[0].w = 1;
			nm = 1;
		}
	} else {
		int have_hist = 0;
		for (int k = 0; k < nold; k++)
			have_hist |= old[k].side == 0;
		clear = INFINITY;
		fc_vec3 cu[NC];
		double cdw[NC];
		int nc = 0;
		if (full || !have_hist) {
			fc_vec3 mb = fc_quat_rotate_inv(d->q[a], fc_v3_scale(n, -1));
			fc_mat3 R = fc_quat_to_mat3(d->q[a]);
			double *cd = cdw;
			/* the direction of the wall: ascent to the support point */
			cu[nc] = mb;
			cd[nc++] = 0;
			for (int k = 0; k < sh->nn; k++) {
				double pen = fc_v3_dot(sh->node[k], mb) - h;
				if (pen <= 0)
					continue;
				fc_vec3 x = fc_v3_add(d->x[a], fc_m3_mul_v(&R, sh->node[k]));
				if (over_hole(d, w, x))
					continue;
				int at = nc < NC ? nc : NC;
				while (at > 0 && cd[at - 1] < pen)
					at--;
				if (at >= NC)
					continue;
				int last = nc < NC ? nc : NC - 1;
				for (int i = last; i > at; i--) {
					cu[i] = cu[i - 1];
					cd[i] = cd[i - 1];
				}
				cu[at] = sh->node_u[k];
				cd[at] = pen;
				if (nc < NC)
					nc++;
			}
		}
		if (full || !have_hist)
			nc = thin_candidates(cu, cdw, nc, sh->nn);
		for (int k = 0; k < nold && nc < NC; k++)
			if (old[k].side == 0)
				cu[nc++] = old[k].uw;
		for (int k = 0; k < nc; k++) {
			refine_wall(d, a, w, n, cu[k], &z[nz++]);
			clear = fmin(clear, -z[nz - 1].depth);
		}
		nm = weigh_maxima(d, a, w, wall_depth_fn, z, nz, m, DEM_MAX_ZONES);
	}
	/* hole rims: sharp edges sampled as points, tested against the fruit;
	 * each run of penetrating points along a rim is one contact */
	if (w != FC_WALL_LID && d->nrim[w]) {
		const fc_vec3 *rp = d->rim[w];
		int nr = d->nrim[w], cur = -1, last = -2;
		double r2 = sh->r_max * sh->r_max;
		for (int i = 0; i < nr; i++) {
			double q2 = fc_v3_norm2(fc_v3_sub(rp[i], d->x[a]));
			if (q2 > r2) {
				clear = fmin(clear, sqrt(q2) - sh->r_max);
				continue;
			}
			fc_vec3 na;
			double phi = fc_dem_phi(d, a, rp[i], &na);
			if (phi >= 0) {
				clear = fmin(clear, 0.5 * phi);
				continue;
			}
			int same = cur >= 0 && d->rim_loop[w][i] == d->rim_loop[w][last] &&
			           i - last <= 3;
			if (!same) {
				if (nm == DEM_MAX_ZONES)
					break;
				cur = nm++;
				m[cur].depth = -1;
			}
			last = i;
			if (-phi > m[cur].depth) {
				m[cur].side = 2;
				m[cur].uw = rp[i];
				m[cur].depth = -phi;
				m[cur].n = fc_v3_scale(na, -1);
				m[cur].x = fc_v3_axpy(rp[i], -0.5 * phi, na);
				m[cur].w = 1;
			}
		}
	}
	if (nm == 0) {
		/* spheres and the lid: no record; otherwise the clearance */
		if (!sh->sphere && w != FC_WALL_LID && clear > 0 && isfinite(clear))
			return gap_record(out, 0.9 * clear);
		return 0;
	}
	for (int i = 0; i < nm; i++) {
		zone_to_contact(&m[i], &out[i]);
		inherit(&out[i], old, nold, tol);
	}
	return nm;
}

/* ---------------------------------------------------------------- contact law */

void fc_dem_contact_force(fc_dem *d, dem_contact *c)
{
	const fc_dem_material *mt = &d->o.mat;
	int a = c->a, b = c->b;
	const dem_shape *sa = &d->shape[d->sh[a]];
	double E2 = mt->E, n2 = mt->nu, mu = mt->mu_ff, Rs, ms;
	fc_vec3 wa = fc_dem_omega(d, a), wb = fc_v3(0, 0, 0);
	fc_vec3 va = fc_v3_add(d->v[a], fc_v3_cross(wa, fc_v3_sub(c->x, d->x[a])));
	fc_vec3 vb = fc_v3(0, 0, 0);
	if (b >= 0) {
		const dem_shape *sb = &d->shape[d->sh[b]];
		Rs = sa->r_eq * sb->r_eq / (sa->r_eq + sb->r_eq);
		ms = d->m[a] * d->m[b] / (d->m[a] + d->m[b]);
		wb = fc_dem_omega(d, b);
		vb = fc_v3_add(d->v[b], fc_v3_cross(wb, fc_v3_sub(c->x, d->x[b])));
	} else {
		E2 = mt->E_wall;
		n2 = mt->nu_wall;
		mu = mt->mu_fw;
		Rs = sa->r_eq;
		ms = d->m[a];
	}
	double Es = 1.0 / ((1 - mt->nu * mt->nu) / mt->E + (1 - n2 * n2) / E2);
	double Gs = 1.0 / (2 * (2 - mt->nu) * (1 + mt->nu) / mt->E +
	                   2 * (2 - n2) * (1 + n2) / E2);
	double e = mt->restitution, le = log(e);
	double beta = le / sqrt(le * le + FC_PI * FC_PI);
	fc_vec3 vr = fc_v3_sub(va, vb), n = c->n;
	double vn = fc_v3_dot(vr, n);
	fc_vec3 vt = fc_v3_axpy(vr, -vn, n);
	double sq = sqrt(Rs * c->depth);
	double Sn = 2 * Es * sq, kn = 4.0 / 3.0 * Es * sq;
	double gn = -2 * sqrt(5.0 / 6.0) * beta * sqrt(Sn * ms);
	double Fn = kn * c->depth - gn * vn;
	if (Fn < 0)
		Fn = 0; /* no attraction while separating */
	double kt = 8 * Gs * sq;
	double gt = -2 * sqrt(5.0 / 6.0) * beta * sqrt(kt * ms);
	/* the spring follows the tangent plane, keeping its length */
	fc_vec3 xi = c->xi;
	double l0 = fc_v3_norm(xi);
	xi = fc_v3_axpy(xi, -fc_v3_dot(xi, n), n);
	double l1 = fc_v3_norm(xi);
	if (l1 > 0)
		xi = fc_v3_scale(xi, l0 / l1);
	xi = fc_v3_axpy(xi, d->dt, vt);
	fc_vec3 fs = fc_v3_scale(xi, -kt);
	fc_vec3 ft = fc_v3_axpy(fs, -gt, vt);
	double fsn = fc_v3_norm(fs), cap = mu * Fn;
	if (fsn > cap) {
		/* sliding: the spring is cut back to the Coulomb limit */
		xi = fsn > 0 ? fc_v3_scale(xi, cap / fsn) : xi;
		ft = fc_v3_scale(xi, -kt);
	}
	c->xi = xi;
	c->f = fc_v3_scale(fc_v3_axpy(ft, Fn, n), c->w);
	/* rolling resistance (Ai et al. 2011, model C, "EPSD"): an
	 * incremental torque spring on the relative rolling rotation, capped
	 * at mu_r R* Fn, with viscous damping of ratio eta_r while below the
	 * cap; moments of inertia about the contact point from 1.4 m r^2 */
	fc_vec3 mr = fc_v3(0, 0, 0);
	c->md = fc_v3(0, 0, 0);
	if (mt->mu_roll > 0) {
		/* rolling and twisting (about n) alike: a point contact resists
		 * neither, a real one both (LIGGGHTS' torsionTorque on) */
		fc_vec3 wr = fc_v3_sub(wa, wb);
		double kr = 2.25 * mt->mu_roll * mt->mu_roll * Rs * Rs * kn;
		mr = fc_v3_axpy(c->mr, -kr * d->dt, wr);
		double mmax = mt->mu_roll * Rs * Fn, ml = fc_v3_norm(mr);
		if (ml > mmax) {
			mr = fc_v3_scale(mr, mmax / ml);
		} else {
			double Ia = 1.4 * d->m[a] * sa->r_eq * sa->r_eq, Ir = Ia;
			if (b >= 0) {
				const dem_shape *sb = &d->shape[d->sh[b]];
				double Ib = 1.4 * d->m[b] * sb->r_eq * sb->r_eq;
				Ir = Ia * Ib / (Ia + Ib);
			}
			double cr = mt->eta_roll * 2.0 * sqrt(Ir * kr);
			c->md = fc_v3_scale(wr, -cr);
		}
	}
	c->mr = mr; /* unweighted: the spring state */
}
