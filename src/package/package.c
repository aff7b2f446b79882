/* Packages: walls with vent holes, presets, exact inside and distance
 * queries. */
#include "fruitcool/package.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

static const char *const wall_names[FC_WALL_COUNT] = {"x-", "x+", "y-",
                                                      "y+", "floor", "lid"};

const char *fc_wall_name(int w)
{
	return w >= 0 && w < FC_WALL_COUNT ? wall_names[w] : "?";
}

int fc_wall_from_name(const char *name)
{
	for (int w = 0; w < FC_WALL_COUNT; w++)
		if (!strcasecmp(name, wall_names[w]))
			return w;
	if (!strcasecmp(name, "z-"))
		return FC_WALL_FLOOR;
	if (!strcasecmp(name, "z+"))
		return FC_WALL_LID;
	return -1;
}

static const char *const preset_names[] = {"supervent", "open-box", "bin"};

const char *const *fc_package_presets(int *n)
{
	*n = 3;
	return preset_names;
}

/* Place the walls on the outer box. */
static void layout(fc_package *p)
{
	for (int w = 0; w < FC_WALL_COUNT; w++) {
		fc_wall *wl = &p->wall[w];
		int a = w / 2, hi = w % 2;
		wl->axis = a;
		wl->high = hi;
		wl->thickness = p->board;
		wl->ua = a == 0 ? 1 : 0;
		wl->va = a == 2 ? 1 : 2;
		wl->n = fc_v3(0, 0, 0);
		fc_v3_set(&wl->n, a, hi ? -1.0 : 1.0);
		double inner = hi ? fc_v3_get(p->hi, a) - p->board :
		                    fc_v3_get(p->lo, a) + p->board;
		wl->c = hi ? -inner : inner;
		wl->ou = fc_v3_get(p->lo, wl->ua);
		wl->ov = fc_v3_get(p->lo, wl->va);
		wl->u0 = 0;
		wl->u1 = fc_v3_get(p->hi, wl->ua) - fc_v3_get(p->lo, wl->ua);
		wl->v0 = 0;
		wl->v1 = fc_v3_get(p->hi, wl->va) - fc_v3_get(p->lo, wl->va);
		if (w != FC_WALL_LID)
			wl->present = 1;
	}
}

static fc_status alloc_package(const char *name, double lx, double ly,
                               double lz, double board, fc_package **out)
{
	fc_package *p;
	FC_CALLOC(p, 1);
	snprintf(p->name, sizeof p->name, "%s", name);
	p->lo = fc_v3(0, 0, 0);
	p->hi = fc_v3(lx, ly, lz);
	p->board = board;
	layout(p);
	*out = p;
	return FC_OK;
}

fc_status fc_package_add_hole(fc_package *p, int w, const fc_hole *h)
{
	FC_CHECK(w >= 0 && w < FC_WALL_COUNT, FC_ERR_ARG, "no wall %d", w);
	fc_wall *wl = &p->wall[w];
	fc_hole *nh = fc_realloc(wl->holes, (size_t)wl->nholes + 1, sizeof *nh);
	FC_CHECK(nh, FC_ERR_NOMEM, "out of memory");
	wl->holes = nh;
	wl->holes[wl->nholes++] = *h;
	return FC_OK;
}

void fc_package_clear_holes(fc_package *p, int w)
{
	for (int k = 0; k < FC_WALL_COUNT; k++)
		if (w < 0 || k == w) {
			fc_free(p->wall[k].holes);
			p->wall[k].holes = NULL;
			p->wall[k].nholes = 0;
		}
}

/* The Supervent vents (an assumption: the carton's vent geometry is not
 * published; see docs/package.md): on each end face four horizontal
 * stadium slots 85 mm long, two centred 30 mm above the floor and two
 * 30 mm below the top, at a quarter and three quarters of the width. Their
 * width, 10.3 mm (4.2 % of the face open), is the one calibrated value of
 * fruitcool: it makes the box pressure drop of the seed's packing of 55
 * Braeburn apples 141.2 Pa at 2 l/(kg s) on the seed's resolution
 * (docs/package.md, "Calibration"). */
static fc_status supervent_vents(fc_package *p, double scale)
{
	const double len = 0.085, wid = 0.0103 * scale; /* calibrated width */
	double W = p->hi.y - p->lo.y, H = p->hi.z - p->lo.z;
	const double us[2] = {0.25 * W, 0.75 * W}, vs[2] = {0.030, H - 0.030};
	for (int w = FC_WALL_XLO; w <= FC_WALL_XHI; w++)
		for (int i = 0; i < 2; i++)
			for (int j = 0; j < 2; j++) {
				fc_hole h = {FC_HOLE_SLOT, us[i], vs[j],
				             fmax(len, wid), wid, 0.0};
				FC_TRY(fc_package_add_hole(p, w, &h));
			}
	return FC_OK;
}

fc_status fc_package_create_preset(const char *name, fc_package **out)
{
	*out = NULL;
	fc_package *p = NULL;
	if (!strcasecmp(name, "supervent") || !strcasecmp(name, "open-box")) {
		FC_TRY(alloc_package(name, 0.400, 0.300, 0.270, 0.005, &p));
		if (!strcasecmp(name, "supervent")) {
			fc_status st = supervent_vents(p, 1.0);
			if (st != FC_OK) {
				fc_package_destroy(&p);
				return st;
			}
		}
	} else if (!strcasecmp(name, "bin")) {
		FC_TRY(alloc_package(name, 1.2, 1.0, 0.8, 0.020, &p));
	} else {
		return FC_FAIL(FC_ERR_ARG,
		               "unknown package preset '%s' (supervent, open-box, "
		               "bin)",
		               name);
	}
	*out = p;
	return FC_OK;
}

fc_status fc_package_set_box(fc_package *p, double lx, double ly, double lz,
                             double board)
{
	FC_CHECK(lx > 0 && ly > 0 && lz > 0 && board > 0, FC_ERR_ARG,
	         "package dimensions %g x %g x %g m, board %g m must be positive",
	         lx, ly, lz, board);
	FC_CHECK(lx > 2 * board && ly > 2 * board && lz > 2 * board, FC_ERR_ARG,
	         "board %g m leaves no inner space in %g x %g x %g m", board, lx,
	         ly, lz);
	int lid = p->wall[FC_WALL_LID].present;
	p->hi = fc_v3_add(p->lo, fc_v3(lx, ly, lz));
	p->board = board;
	layout(p);
	p->wall[FC_WALL_LID].present = lid;
	return FC_OK;
}

void fc_package_set_lid(fc_package *p, int present)
{
	p->wall[FC_WALL_LID].present = present ? 1 : 0;
}

fc_status fc_package_copy(const fc_package *p, fc_package **out)
{
	fc_package *q;
	FC_CALLOC(q, 1);
	*q = *p;
	for (int w = 0; w < FC_WALL_COUNT; w++) {
		q->wall[w].holes = NULL;
		if (!p->wall[w].nholes)
			continue;
		q->wall[w].holes = fc_malloc((size_t)p->wall[w].nholes,
		                             sizeof(fc_hole));
		if (!q->wall[w].holes) {
			for (int k = 0; k < w; k++)
				fc_free(q->wall[k].holes);
			fc_free(q);
			return FC_FAIL(FC_ERR_NOMEM, "out of memory");
		}
		memcpy(q->wall[w].holes, p->wall[w].holes,
		       (size_t)p->wall[w].nholes * sizeof(fc_hole));
	}
	*out = q;
	return FC_OK;
}

void fc_package_destroy(fc_package **p)
{
	if (!p || !*p)
		return;
	fc_package_clear_holes(*p, -1);
	fc_free(*p);
	*p = NULL;
}

fc_status fc_hole_parse(const char *line, int *wall, fc_hole *h)
{
	char wn[16], sn[16];
	double u, v, w, hh, ang = 0;
	char extra;
	int n = sscanf(line, "%15s %15s %lf %lf %lf %lf %lf %c", wn, sn, &u, &v,
	               &w, &hh, &ang, &extra);
	FC_CHECK(n == 6 || n == 7, FC_ERR_PARSE,
	         "hole '%s': expected 'WALL SHAPE U V W H [ANGLE]' (mm, degrees)",
	         line);
	int wi = fc_wall_from_name(wn);
	FC_CHECK(wi >= 0, FC_ERR_PARSE,
	         "hole '%s': unknown wall '%s' (x- x+ y- y+ floor lid)", line, wn);
	fc_hole_shape s;
	if (!strcasecmp(sn, "rect"))
		s = FC_HOLE_RECT;
	else if (!strcasecmp(sn, "circle"))
		s = FC_HOLE_CIRCLE;
	else if (!strcasecmp(sn, "slot"))
		s = FC_HOLE_SLOT;
	else
		return FC_FAIL(FC_ERR_PARSE,
		               "hole '%s': unknown shape '%s' (rect circle slot)",
		               line, sn);
	FC_CHECK(w > 0 && hh > 0 && isfinite(u) && isfinite(v) &&
	                 isfinite(ang),
	         FC_ERR_ARG, "hole '%s': sizes must be positive", line);
	if (s == FC_HOLE_CIRCLE)
		hh = w;
	FC_CHECK(s != FC_HOLE_SLOT || w >= hh, FC_ERR_ARG,
	         "hole '%s': a slot's length %g mm is shorter than its width %g "
	         "mm",
	         line, w, hh);
	*wall = wi;
	h->shape = s;
	h->u = 1e-3 * u;
	h->v = 1e-3 * v;
	h->w = 1e-3 * w;
	h->h = 1e-3 * hh;
	h->angle = ang * FC_PI / 180.0;
	return FC_OK;
}

fc_status fc_package_from_params(const fc_params *prm, fc_package **out)
{
	*out = NULL;
	const fc_params_package *pp = &prm->package;
	fc_package *p;
	FC_TRY(fc_package_create_preset(pp->preset, &p));
	fc_status st = FC_OK;
	double lx = pp->length > 0 ? pp->length : p->hi.x - p->lo.x;
	double ly = pp->width > 0 ? pp->width : p->hi.y - p->lo.y;
	double lz = pp->height > 0 ? pp->height : p->hi.z - p->lo.z;
	double bd = pp->board > 0 ? pp->board : p->board;
	FC_TRY_GOTO(st, fc_package_set_box(p, lx, ly, lz, bd), fail);
	fc_package_set_lid(p, pp->lid);
	if (pp->hole[0]) {
		fc_package_clear_holes(p, -1);
		char buf[FC_PARAM_LISTLEN];
		snprintf(buf, sizeof buf, "%s", pp->hole);
		for (char *s = buf; s && *s;) {
			char *e = strchr(s, '\n');
			if (e)
				*e = '\0';
			int w;
			fc_hole h;
			FC_TRY_GOTO(st, fc_hole_parse(s, &w, &h), hole_fail);
			FC_TRY_GOTO(st, fc_package_add_hole(p, w, &h), hole_fail);
			s = e ? e + 1 : NULL;
		}
	} else if (!strcasecmp(pp->preset, "supervent")) {
		/* the preset's vents, on the (possibly resized) faces */
		fc_package_clear_holes(p, -1);
		FC_TRY_GOTO(st, supervent_vents(p, pp->vent_scale), fail);
	}
	st = fc_package_check(p);
	if (st != FC_OK) {
		if (pp->hole[0])
			goto hole_fail;
		goto fail;
	}
	*out = p;
	return FC_OK;
hole_fail: {
	/* name the case-file lines of the holes */
	char where[600];
	fc_params_where(prm, "package", "hole", where, sizeof where);
	fc_error_prefix("%s: ", where);
}
fail:
	fc_package_destroy(&p);
	return st;
}

/* ---------------------------------------------------------------- holes */

/* Hole-local coordinates: along and across its long axis. */
static void hole_local(const fc_hole *h, double u, double v, double *a,
                       double *b)
{
	double du = u - h->u, dv = v - h->v, c = cos(h->angle), s = sin(h->angle);
	*a = c * du + s * dv;
	*b = -s * du + c * dv;
}

/* Signed distance and its gradient (in hole-local a, b). */
static double hole_sdf_local(const fc_hole *h, double a, double b, double *ga,
                             double *gb)
{
	switch (h->shape) {
	case FC_HOLE_CIRCLE: {
		double r = hypot(a, b);
		if (ga) {
			*ga = r > 0 ? a / r : 1;
			*gb = r > 0 ? b / r : 0;
		}
		return r - 0.5 * h->w;
	}
	case FC_HOLE_SLOT: {
		double half = 0.5 * (h->w - h->h), rad = 0.5 * h->h;
		double ca = a > half ? a - half : (a < -half ? a + half : 0);
		double r = hypot(ca, b);
		if (ga) {
			*ga = r > 0 ? ca / r : 0;
			*gb = r > 0 ? b / r : 1;
		}
		return r - rad;
	}
	default: {
		double dx = fabs(a) - 0.5 * h->w, dy = fabs(b) - 0.5 * h->h;
		double ox = fmax(dx, 0), oy = fmax(dy, 0), o = hypot(ox, oy);
		double sa = a < 0 ? -1 : 1, sb = b < 0 ? -1 : 1;
		if (o > 0) {
			if (ga) {
				*ga = sa * ox / o;
				*gb = sb * oy / o;
			}
			return o;
		}
		if (ga) {
			*ga = dx > dy ? sa : 0;
			*gb = dx > dy ? 0 : sb;
		}
		return fmax(dx, dy);
	}
	}
}

double fc_hole_sdf(const fc_hole *h, double u, double v)
{
	double a, b;
	hole_local(h, u, v, &a, &b);
	return hole_sdf_local(h, a, b, NULL, NULL);
}

double fc_hole_area(const fc_hole *h)
{
	switch (h->shape) {
	case FC_HOLE_CIRCLE:
		return FC_PI * 0.25 * h->w * h->w;
	case FC_HOLE_SLOT:
		return (h->w - h->h) * h->h + FC_PI * 0.25 * h->h * h->h;
	default:
		return h->w * h->h;
	}
}

void fc_hole_bounds(const fc_hole *h, double *u0, double *u1, double *v0,
                    double *v1)
{
	double c = fabs(cos(h->angle)), s = fabs(sin(h->angle));
	double eu, ev;
	if (h->shape == FC_HOLE_CIRCLE) {
		eu = ev = 0.5 * h->w;
	} else if (h->shape == FC_HOLE_SLOT) {
		double half = 0.5 * (h->w - h->h), r = 0.5 * h->h;
		eu = half * c + r;
		ev = half * s + r;
	} else {
		eu = 0.5 * (h->w * c + h->h * s);
		ev = 0.5 * (h->w * s + h->h * c);
	}
	*u0 = h->u - eu;
	*u1 = h->u + eu;
	*v0 = h->v - ev;
	*v1 = h->v + ev;
}

int fc_wall_in_hole(const fc_wall *w, double u, double v)
{
	for (int k = 0; k < w->nholes; k++)
		if (fc_hole_sdf(&w->holes[k], u, v) < 0)
			return 1;
	return 0;
}

/* Do two holes overlap? Sample the boundary of one against the other and
 * test the centres (exact enough for the shapes used: a miss requires a
 * sliver thinner than the sampling). */
static int holes_overlap(const fc_hole *a, const fc_hole *b)
{
	double au0, au1, av0, av1, bu0, bu1, bv0, bv1;
	fc_hole_bounds(a, &au0, &au1, &av0, &av1);
	fc_hole_bounds(b, &bu0, &bu1, &bv0, &bv1);
	if (au1 <= bu0 || bu1 <= au0 || av1 <= bv0 || bv1 <= av0)
		return 0;
	if (fc_hole_sdf(a, b->u, b->v) < 0 || fc_hole_sdf(b, a->u, a->v) < 0)
		return 1;
	const fc_hole *hs[2] = {a, b};
	for (int k = 0; k < 2; k++) {
		const fc_hole *p = hs[k], *q = hs[1 - k];
		double pu0, pu1, pv0, pv1;
		fc_hole_bounds(p, &pu0, &pu1, &pv0, &pv1);
		const int n = 400;
		for (int i = 0; i < n; i++)
			for (int j = 0; j < 8; j++) {
				double u = pu0 + (pu1 - pu0) * (i + 0.5) / n;
				double v = pv0 + (pv1 - pv0) * (j + 0.5) / 8;
				if (fc_hole_sdf(p, u, v) < 0 &&
				    fc_hole_sdf(q, u, v) < 0)
					return 1;
			}
	}
	return 0;
}

fc_status fc_package_check(const fc_package *p)
{
	fc_vec3 lo, hi;
	fc_package_inner(p, &lo, &hi);
	FC_CHECK(hi.x > lo.x && hi.y > lo.y && hi.z > lo.z, FC_ERR_ARG,
	         "package '%s' has no inner space", p->name);
	for (int w = 0; w < FC_WALL_COUNT; w++) {
		const fc_wall *wl = &p->wall[w];
		for (int k = 0; k < wl->nholes; k++) {
			const fc_hole *h = &wl->holes[k];
			FC_CHECK(h->w > 0 && h->h > 0, FC_ERR_ARG,
			         "wall %s, hole %d: sizes must be positive",
			         fc_wall_name(w), k + 1);
			FC_CHECK(wl->present, FC_ERR_ARG,
			         "wall %s has holes but is not present (no lid?)",
			         fc_wall_name(w));
			double u0, u1, v0, v1;
			fc_hole_bounds(h, &u0, &u1, &v0, &v1);
			FC_CHECK(u0 >= wl->u0 && u1 <= wl->u1 && v0 >= wl->v0 &&
			                 v1 <= wl->v1,
			         FC_ERR_ARG,
			         "wall %s, hole %d at (%.1f, %.1f) mm extends beyond "
			         "the face (%.0f x %.0f mm)",
			         fc_wall_name(w), k + 1, 1e3 * h->u, 1e3 * h->v,
			         1e3 * (wl->u1 - wl->u0), 1e3 * (wl->v1 - wl->v0));
			for (int q = 0; q < k; q++)
				FC_CHECK(!holes_overlap(h, &wl->holes[q]), FC_ERR_ARG,
				         "wall %s: holes %d and %d overlap",
				         fc_wall_name(w), q + 1, k + 1);
		}
	}
	return FC_OK;
}

void fc_package_inner(const fc_package *p, fc_vec3 *lo, fc_vec3 *hi)
{
	double b = p->board;
	*lo = fc_v3_add(p->lo, fc_v3(b, b, b));
	*hi = fc_v3_sub(p->hi, fc_v3(b, b, p->wall[FC_WALL_LID].present ? b : 0));
}

double fc_package_open_area(const fc_package *p, int w, double *fraction)
{
	const fc_wall *wl = &p->wall[w];
	double a = 0;
	for (int k = 0; k < wl->nholes; k++)
		a += fc_hole_area(&wl->holes[k]);
	if (fraction)
		*fraction = a / ((wl->u1 - wl->u0) * (wl->v1 - wl->v0));
	return a;
}

/* ---------------------------------------------------------------- distances */

void fc_wall_local(const fc_wall *w, fc_vec3 x, double *u, double *v,
                   double *d)
{
	*u = fc_v3_get(x, w->ua) - w->ou;
	*v = fc_v3_get(x, w->va) - w->ov;
	*d = w->c - fc_v3_dot(w->n, x);
}

/* 2-D signed distance to the board's face region R = rectangle minus holes,
 * exact because the holes lie strictly inside the rectangle and do not
 * overlap; (gu, gv) its gradient. */
static double face_sdf(const fc_wall *w, double u, double v, double *gu,
                       double *gv)
{
	double dx = fmax(w->u0 - u, u - w->u1), dy = fmax(w->v0 - v, v - w->v1);
	double s, su = 0, sv = 0;
	double su_sign = u < 0.5 * (w->u0 + w->u1) ? -1 : 1;
	double sv_sign = v < 0.5 * (w->v0 + w->v1) ? -1 : 1;
	if (dx > 0 || dy > 0) {
		double ox = fmax(dx, 0), oy = fmax(dy, 0);
		s = hypot(ox, oy);
		su = su_sign * ox / s;
		sv = sv_sign * oy / s;
	} else {
		s = fmax(dx, dy);
		if (dx > dy)
			su = su_sign;
		else
			sv = sv_sign;
	}
	for (int k = 0; k < w->nholes; k++) {
		const fc_hole *h = &w->holes[k];
		double a, b, ga, gb;
		hole_local(h, u, v, &a, &b);
		double hs = -hole_sdf_local(h, a, b, &ga, &gb);
		if (hs > s) {
			s = hs;
			double c = cos(h->angle), sn = sin(h->angle);
			/* d(-sdf)/d(u,v): rotate the local gradient back */
			su = -(c * ga - sn * gb);
			sv = -(sn * ga + c * gb);
		}
	}
	if (gu) {
		*gu = su;
		*gv = sv;
	}
	return s;
}

double fc_wall_sdf(const fc_wall *w, fc_vec3 x, fc_vec3 *grad)
{
	double u, v, d, gu, gv;
	fc_wall_local(w, x, &u, &v, &d);
	double a = face_sdf(w, u, v, &gu, &gv);
	double t = w->thickness, sb = d < 0.5 * t ? -1.0 : 1.0;
	double b = fabs(d - 0.5 * t) - 0.5 * t;
	/* extrusion of the face region through the board: exact */
	double s = fmin(fmax(a, b), 0.0) + hypot(fmax(a, 0.0), fmax(b, 0.0));
	if (grad) {
		fc_vec3 ga = fc_v3(0, 0, 0), gb = fc_v3_scale(w->n, -sb);
		fc_v3_set(&ga, w->ua, gu);
		fc_v3_set(&ga, w->va, gv);
		if (a > 0 || b > 0) {
			double ma = fmax(a, 0), mb = fmax(b, 0), m = hypot(ma, mb);
			*grad = fc_v3_scale(fc_v3_axpy(fc_v3_scale(ga, ma), mb, gb),
			                    1.0 / m);
		} else {
			*grad = a > b ? ga : gb;
		}
	}
	return s;
}

double fc_package_sdf(const fc_package *p, fc_vec3 x, fc_vec3 *grad, int *wall)
{
	double best = INFINITY;
	int bw = -1;
	for (int w = 0; w < FC_WALL_COUNT; w++) {
		if (!p->wall[w].present)
			continue;
		fc_vec3 g;
		double s = fc_wall_sdf(&p->wall[w], x, grad ? &g : NULL);
		if (s < best) {
			best = s;
			bw = w;
			if (grad)
				*grad = g;
		}
	}
	if (wall)
		*wall = bw;
	return best;
}

int fc_package_inside_solid(const fc_package *p, fc_vec3 x)
{
	return fc_package_sdf(p, x, NULL, NULL) < 0;
}

/* ---------------------------------------------------------------- rims */

/* Point at arc length s along the boundary of a hole (hole-local a, b),
 * and the perimeter. */
static double hole_perimeter(const fc_hole *h)
{
	switch (h->shape) {
	case FC_HOLE_CIRCLE:
		return FC_PI * h->w;
	case FC_HOLE_SLOT:
		return 2 * (h->w - h->h) + FC_PI * h->h;
	default:
		return 2 * (h->w + h->h);
	}
}

static void hole_point(const fc_hole *h, double s, double *a, double *b)
{
	if (h->shape == FC_HOLE_CIRCLE) {
		double r = 0.5 * h->w, t = s / r;
		*a = r * cos(t);
		*b = r * sin(t);
		return;
	}
	if (h->shape == FC_HOLE_SLOT) {
		double half = 0.5 * (h->w - h->h), r = 0.5 * h->h;
		double L = 2 * half, arc = FC_PI * r;
		if (s < L) { /* bottom edge, left to right */
			*a = -half + s;
			*b = -r;
		} else if (s < L + arc) { /* right end */
			double t = -0.5 * FC_PI + (s - L) / r;
			*a = half + r * cos(t);
			*b = r * sin(t);
		} else if (s < 2 * L + arc) { /* top edge, right to left */
			*a = half - (s - L - arc);
			*b = r;
		} else { /* left end */
			double t = 0.5 * FC_PI + (s - 2 * L - arc) / r;
			*a = -half + r * cos(t);
			*b = r * sin(t);
		}
		return;
	}
	double hw = 0.5 * h->w, hh = 0.5 * h->h;
	if (s < h->w) {
		*a = -hw + s;
		*b = -hh;
	} else if (s < h->w + h->h) {
		*a = hw;
		*b = -hh + (s - h->w);
	} else if (s < 2 * h->w + h->h) {
		*a = hw - (s - h->w - h->h);
		*b = hh;
	} else {
		*a = -hw;
		*b = hh - (s - 2 * h->w - h->h);
	}
}

fc_status fc_wall_rim_points(const fc_wall *w, double spacing, fc_vec3 **pts,
                             int *n)
{
	*pts = NULL;
	*n = 0;
	FC_CHECK(spacing > 0, FC_ERR_ARG, "rim spacing must be positive");
	int total = 0;
	for (int k = 0; k < w->nholes; k++)
		total += 2 * (int)ceil(hole_perimeter(&w->holes[k]) / spacing);
	if (!total)
		return FC_OK;
	fc_vec3 *p = fc_malloc((size_t)total, sizeof *p);
	FC_CHECK(p, FC_ERR_NOMEM, "out of memory");
	int m = 0;
	double na = fc_v3_get(w->n, w->axis);
	for (int k = 0; k < w->nholes; k++) {
		const fc_hole *h = &w->holes[k];
		double per = hole_perimeter(h);
		int ns = (int)ceil(per / spacing);
		double c = cos(h->angle), sn = sin(h->angle);
		for (int i = 0; i < ns; i++) {
			double a, b;
			hole_point(h, per * i / ns, &a, &b);
			double u = h->u + c * a - sn * b, v = h->v + sn * a + c * b;
			for (int face = 0; face < 2; face++) {
				double d = face ? w->thickness : 0.0;
				fc_vec3 x = fc_v3(0, 0, 0);
				fc_v3_set(&x, w->ua, w->ou + u);
				fc_v3_set(&x, w->va, w->ov + v);
				fc_v3_set(&x, w->axis, (w->c - d) / na);
				p[m++] = x;
			}
		}
	}
	*pts = p;
	*n = m;
	return FC_OK;
}
