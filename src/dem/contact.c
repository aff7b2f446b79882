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

/* The deepest point of body S's surface inside body O, refined from
 * direction u (S's frame) along the common normal. */
static void refine_pair(const fc_dem *d, int S, int O, fc_vec3 u,
                        dem_zone *z)
{
	const dem_shape *ss = &d->shape[d->sh[S]], *so = &d->shape[d->sh[O]];
	fc_vec3 ns, nO;
	fc_vec3 x = fc_v3_add(d->x[S],
	                      fc_quat_rotate(d->q[S], shape_surface(ss, u, &ns)));
	double phi = fc_dem_phi(d, O, x, &nO);
	double w = so->r_eq / (ss->r_eq + so->r_eq);
	for (int it = 0; it < 4; it++) {
		fc_vec3 target = fc_quat_rotate_inv(d->q[S], fc_v3_scale(nO, -1));
		fc_vec3 step = fc_v3_sub(target, ns);
		if (fc_v3_norm2(step) < 1e-16)
			break;
		fc_vec3 u1 = fc_v3_normalize(fc_v3_axpy(u, w, step)), ns1, n1;
		fc_vec3 x1 = fc_v3_add(
			d->x[S], fc_quat_rotate(d->q[S], shape_surface(ss, u1, &ns1)));
		double phi1 = fc_dem_phi(d, O, x1, &n1);
		if (phi1 < phi) {
			u = u1;
			x = x1;
			phi = phi1;
			nO = n1;
			ns = ns1;
		} else {
			w *= 0.5; /* overshoot: a shorter step next */
		}
	}
	z->uw = u;
	z->depth = -phi;
	z->n = nO; /* outward normal of O: the force on S acts along it */
	z->x = fc_v3_axpy(x, -0.5 * phi, nO);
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

/* Group the penetrating nodes (s->pen, npen of them, with s->phi) into zones
 * through the neighbour graph; returns the deepest node of each zone. */
static int zones_of(const dem_shape *sh, dem_scratch *s, int npen, int *deep,
                    int maxz)
{
	int nz = 0;
	for (int p = 0; p < npen; p++)
		s->mark[s->pen[p]] = -1; /* penetrating, not yet in a zone */
	for (int p = 0; p < npen; p++) {
		int k0 = s->pen[p];
		if (s->mark[k0] != -1)
			continue;
		int zone = nz < maxz ? nz : maxz - 1;
		if (nz < maxz) {
			deep[nz] = k0;
			nz++;
		}
		int top = 0;
		s->stack[top++] = k0;
		s->mark[k0] = zone + 1;
		while (top) {
			int k = s->stack[--top];
			if (s->phi[k] < s->phi[deep[zone]])
				deep[zone] = k;
			const int *nb = sh->nbr + (size_t)k * DEM_NBR;
			for (int j = 0; j < DEM_NBR; j++)
				if (s->mark[nb[j]] == -1) {
					s->mark[nb[j]] = zone + 1;
					s->stack[top++] = nb[j];
				}
		}
	}
	for (int p = 0; p < npen; p++)
		s->mark[s->pen[p]] = 0;
	return nz;
}

/* Nodes of S inside O: zones, each refined. Returns zones written. */
static int scan_pair(const fc_dem *d, dem_scratch *s, int S, int O, int side,
                     dem_zone *z, int maxz)
{
	const dem_shape *ss = &d->shape[d->sh[S]], *so = &d->shape[d->sh[O]];
	fc_vec3 e = fc_v3_sub(d->x[O], d->x[S]);
	double dist = fc_v3_norm(e);
	if (dist < 1e-12)
		return 0;
	fc_vec3 eb = fc_quat_rotate_inv(d->q[S], fc_v3_scale(e, 1.0 / dist));
	double cc = cull_cos(dist, ss->r_min, ss->r_max, so->r_max);
	fc_mat3 R = fc_quat_to_mat3(d->q[S]);
	int npen = 0;
	for (int k = 0; k < ss->nn; k++) {
		if (fc_v3_dot(ss->node_u[k], eb) < cc)
			continue;
		fc_vec3 x = fc_v3_add(d->x[S], fc_m3_mul_v(&R, ss->node[k]));
		double phi = fc_dem_phi(d, O, x, NULL);
		if (phi < 0) {
			s->phi[k] = phi;
			s->pen[npen++] = k;
		}
	}
	if (!npen)
		return 0;
	int deep[DEM_MAX_ZONES];
	int nz = zones_of(ss, s, npen, deep, maxz);
	for (int i = 0; i < nz; i++) {
		refine_pair(d, S, O, ss->node_u[deep[i]], &z[i]);
		z[i].side = side;
	}
	return nz;
}

/* Keep the deepest zones, one per neighbourhood of radius tol. */
static int merge_zones(dem_zone *z, int nz, double tol, dem_zone *out, int maxz)
{
	int nout = 0;
	for (;;) {
		int best = -1;
		for (int i = 0; i < nz; i++)
			if (z[i].depth > 0 && (best < 0 || z[i].depth > z[best].depth))
				best = i;
		if (best < 0 || nout == maxz)
			break;
		out[nout++] = z[best];
		for (int i = 0; i < nz; i++)
			if (i != best &&
			    fc_v3_norm2(fc_v3_sub(z[i].x, z[best].x)) < tol * tol)
				z[i].depth = -1;
		z[best].depth = -1;
	}
	return nout;
}

/* History: the nearest old contact within tol gives its tangential spring. */
static void inherit(dem_contact *c, const dem_contact *old, int nold, double tol)
{
	c->xi = fc_v3(0, 0, 0);
	double best = tol * tol;
	for (int k = 0; k < nold; k++) {
		double d2 = fc_v3_norm2(fc_v3_sub(old[k].x, c->x));
		if (d2 < best) {
			best = d2;
			c->xi = old[k].xi;
		}
	}
}

static void zone_to_contact(const dem_zone *z, int force_on_a_sign,
                            dem_contact *c)
{
	memset(c, 0, sizeof *c);
	c->side = z->side;
	c->uw = z->uw;
	c->x = z->x;
	c->n = fc_v3_scale(z->n, force_on_a_sign);
	c->depth = z->depth;
}

int fc_dem_pair_contacts(fc_dem *d, dem_scratch *s, int a, int b,
                         const dem_contact *old, int nold, int full,
                         dem_contact *out)
{
	const dem_shape *sa = &d->shape[d->sh[a]], *sb = &d->shape[d->sh[b]];
	double tol = 0.25 * fmin(sa->r_eq, sb->r_eq);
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
		inherit(out, old, nold, tol);
		return 1;
	}
	dem_zone z[2 * DEM_MAX_ZONES], m[DEM_MAX_ZONES];
	int nz = 0;
	if (full || nold == 0) {
		nz = scan_pair(d, s, a, b, 0, z, DEM_MAX_ZONES);
		nz += scan_pair(d, s, b, a, 1, z + nz, DEM_MAX_ZONES);
	} else {
		/* warm start: refine the zones of the last step from where
		 * they were; new zones wait for the next full scan */
		for (int k = 0; k < nold && nz < 2 * DEM_MAX_ZONES; k++) {
			int S = old[k].side ? b : a, O = old[k].side ? a : b;
			refine_pair(d, S, O, old[k].uw, &z[nz]);
			z[nz].side = old[k].side;
			nz++;
		}
	}
	/* the force on a: along n_b for a's points in b, against n_a for b's
	 * points in a */
	for (int i = 0; i < nz; i++)
		if (z[i].side)
			z[i].n = fc_v3_scale(z[i].n, -1);
	int nm = merge_zones(z, nz, tol, m, DEM_MAX_ZONES);
	for (int i = 0; i < nm; i++) {
		zone_to_contact(&m[i], 1, &out[i]);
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

/* The deepest point of body a behind the plane (n, c), refined towards the
 * support point in direction -n, staying off the holes. */
static void refine_wall(const fc_dem *d, int a, int w, fc_vec3 n, double c,
                        fc_vec3 u, dem_zone *z)
{
	const dem_shape *s = &d->shape[d->sh[a]];
	fc_vec3 m = fc_quat_rotate_inv(d->q[a], fc_v3_scale(n, -1)), ns;
	fc_vec3 x = fc_v3_add(d->x[a], fc_quat_rotate(d->q[a],
	                                              shape_surface(s, u, &ns)));
	double sd = fc_v3_dot(n, x) - c, w8 = 1.0;
	for (int it = 0; it < 4; it++) {
		fc_vec3 step = fc_v3_sub(m, ns);
		if (fc_v3_norm2(step) < 1e-16)
			break;
		fc_vec3 u1 = fc_v3_normalize(fc_v3_axpy(u, w8, step)), ns1;
		fc_vec3 x1 = fc_v3_add(d->x[a], fc_quat_rotate(d->q[a],
		                                               shape_surface(s, u1, &ns1)));
		double sd1 = fc_v3_dot(n, x1) - c;
		if (sd1 < sd && !over_hole(d, w, x1)) {
			u = u1;
			x = x1;
			sd = sd1;
			ns = ns1;
		} else {
			w8 *= 0.5;
		}
	}
	z->side = 0;
	z->uw = u;
	z->depth = -sd;
	z->n = n;
	z->x = fc_v3_axpy(x, -0.5 * sd, n);
}

int fc_dem_wall_contacts(fc_dem *d, dem_scratch *s, int a, int w,
                         const dem_contact *old, int nold, int full,
                         dem_contact *out)
{
	fc_vec3 n;
	double c;
	if (!fc_dem_wall_plane(d, w, &n, &c))
		return 0;
	const dem_shape *sh = &d->shape[d->sh[a]];
	double h = fc_v3_dot(n, d->x[a]) - c;
	if (h > sh->r_max)
		return 0;
	dem_zone z[2 * DEM_MAX_ZONES], m[DEM_MAX_ZONES];
	int nz = 0, have_plane_hist = 0;
	for (int k = 0; k < nold; k++)
		have_plane_hist |= old[k].side == 0;
	if (sh->sphere) {
		fc_vec3 foot = fc_v3_axpy(d->x[a], -h, n);
		if (h < sh->radius && !over_hole(d, w, foot)) {
			z[0].side = 0;
			z[0].uw = fc_v3(0, 0, 0);
			z[0].depth = sh->radius - h;
			z[0].n = n;
			z[0].x = fc_v3_axpy(foot, 0.5 * z[0].depth, n);
			nz = 1;
		}
	} else if (full || !have_plane_hist) {
		fc_vec3 mb = fc_quat_rotate_inv(d->q[a], fc_v3_scale(n, -1));
		fc_mat3 R = fc_quat_to_mat3(d->q[a]);
		int npen = 0;
		for (int k = 0; k < sh->nn; k++) {
			double pen = fc_v3_dot(sh->node[k], mb) - h; /* > 0: behind */
			if (pen <= 0)
				continue;
			fc_vec3 x = fc_v3_add(d->x[a], fc_m3_mul_v(&R, sh->node[k]));
			if (over_hole(d, w, x))
				continue;
			s->phi[k] = -pen;
			s->pen[npen++] = k;
		}
		int deep[DEM_MAX_ZONES];
		int nd = npen ? zones_of(sh, s, npen, deep, DEM_MAX_ZONES) : 0;
		for (int i = 0; i < nd; i++)
			refine_wall(d, a, w, n, c, sh->node_u[deep[i]], &z[nz++]);
	} else {
		for (int k = 0; k < nold && nz < DEM_MAX_ZONES; k++)
			if (old[k].side == 0)
				refine_wall(d, a, w, n, c, old[k].uw, &z[nz++]);
	}
	/* hole rims: sharp edges sampled as points, tested against the fruit */
	if (w != FC_WALL_LID && d->nrim[w]) {
		const fc_vec3 *rp = d->rim[w];
		int nr = d->nrim[w], cur = -1, last = -2;
		double r2 = sh->r_max * sh->r_max;
		for (int i = 0; i < nr && nz < 2 * DEM_MAX_ZONES; i++) {
			if (fc_v3_norm2(fc_v3_sub(rp[i], d->x[a])) > r2)
				continue;
			fc_vec3 na;
			double phi = fc_dem_phi(d, a, rp[i], &na);
			if (phi >= 0)
				continue;
			/* points of a loop within 3 indices belong to one zone
			 * (inner and outer face points alternate) */
			int same = cur >= 0 && d->rim_loop[w][i] == d->rim_loop[w][last] &&
			           i - last <= 3;
			if (!same) {
				cur = nz++;
				z[cur].depth = -1;
			}
			last = i;
			if (-phi > z[cur].depth) {
				z[cur].side = 2;
				z[cur].uw = rp[i];
				z[cur].depth = -phi;
				z[cur].n = fc_v3_scale(na, -1);
				z[cur].x = fc_v3_axpy(rp[i], -0.5 * phi, na);
			}
		}
	}
	double tol = 0.25 * sh->r_eq;
	int nm = merge_zones(z, nz, tol, m, DEM_MAX_ZONES);
	for (int i = 0; i < nm; i++) {
		zone_to_contact(&m[i], 1, &out[i]);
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
	fc_vec3 va = fc_v3_add(d->v[a], fc_v3_cross(fc_dem_omega(d, a),
	                                            fc_v3_sub(c->x, d->x[a])));
	fc_vec3 vb = fc_v3(0, 0, 0);
	if (b >= 0) {
		const dem_shape *sb = &d->shape[d->sh[b]];
		Rs = sa->r_eq * sb->r_eq / (sa->r_eq + sb->r_eq);
		ms = d->m[a] * d->m[b] / (d->m[a] + d->m[b]);
		vb = fc_v3_add(d->v[b], fc_v3_cross(fc_dem_omega(d, b),
		                                    fc_v3_sub(c->x, d->x[b])));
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
	c->f = fc_v3_axpy(ft, Fn, n);
}
