/* Steady heat and vapour transfer on a converged flow; per-triangle wall
 * fluxes and heat-transfer coefficients; balances. See docs/heat.md. */
#include "fruitcool/heat.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#define HEAT_RV 461.5 /* gas constant of water vapour [J kg^-1 K^-1] */

void fc_heat_opts_default(fc_heat_opts *o)
{
	memset(o, 0, sizeof *o);
	o->k = 0.02364;
	o->cp = 1006;
	o->prt = 0.85;
	o->t_in = 0;
	o->t_fruit = 20;
	o->vapour = 1;
	o->dv = 2.2e-5;
	o->sct = 0.7;
	o->rh_in = 0.9;
	o->aw = 0.98;
	o->skin = 0;
	o->max_iter = 2000;
	o->tol = 1e-8;
	o->qtol = 1e-5;
	o->scheme = FC_SCHEME_MUSCL;
	o->sweeps = 4;
	o->krylov = 20;
	o->krylov_rtol = 1e-3;
	o->nbins = 40;
	o->hist_max = 4;
	o->project = 1;
	o->wall_floor = FC_IB_WALL_FLOOR;
}

double fc_heat_bytes_per_cell(const fc_heat_opts *o)
{
	/* T and its diffusivity, the same for vapour */
	double fields = o->vapour ? 4 : 2;
	int pc = o->precond;
	if (pc == FC_SPRECOND_AUTO)
		pc = fc_grid_have_mpi() ? FC_SPRECOND_PFMG : FC_SPRECOND_LINES;
	if (o->krylov > 0 && pc == FC_SPRECOND_PFMG)
		/* a scratch field, the matrix (7 entries) and two vectors,
		 * PFMG's levels (operator, interpolation, restriction and
		 * vectors, about 14 fields summed over the coarse levels and
		 * 3 on the finest) and GMRES's krylov + 3 vectors */
		fields += 1 + 9 + 17 + o->krylov + 3;
	else if (o->krylov > 0)
		fields += o->krylov + 2; /* the basis and a work vector */
	return 8 * fields;
}

fc_status fc_heat_opts_from_params(const fc_params *p, fc_heat_opts *o)
{
	fc_heat_opts_default(o);
	o->k = p->heat.conductivity;
	o->cp = p->heat.cp;
	o->prt = p->heat.prt;
	o->t_in = p->heat.t_in;
	o->t_fruit = p->heat.t_fruit;
	o->max_iter = (int)p->heat.max_iter;
	o->tol = p->heat.tol;
	o->qtol = p->heat.flux_tol;
	if (!strcmp(p->heat.scheme, "flow")) {
		o->scheme = -1;
	} else {
		fc_flow_scheme sc;
		if (fc_flow_scheme_parse(p->heat.scheme, &sc))
			return FC_FAIL(FC_ERR_ARG, "heat.scheme = '%s': use flow, "
			               FC_FLOW_SCHEME_NAMES, p->heat.scheme);
		o->scheme = (int)sc;
	}
	o->sweeps = (int)p->heat.sweeps;
	o->krylov = (int)p->heat.krylov;
	o->krylov_rtol = p->heat.krylov_rtol;
	if (!strcmp(p->heat.precond, "auto"))
		o->precond = FC_SPRECOND_AUTO;
	else if (!strcmp(p->heat.precond, "lines"))
		o->precond = FC_SPRECOND_LINES;
	else if (!strcmp(p->heat.precond, "pfmg") && fc_grid_have_mpi())
		o->precond = FC_SPRECOND_PFMG;
	else if (!strcmp(p->heat.precond, "pfmg"))
		return FC_FAIL(FC_ERR_ARG, "heat.precond = pfmg: this fruitcool "
		               "was built without hypre; use auto or lines");
	else
		return FC_FAIL(FC_ERR_ARG, "heat.precond = '%s': use auto, "
		               "pfmg or lines", p->heat.precond);
	o->project = p->heat.project;
	o->nbins = (int)p->heat.hist_bins;
	o->hist_max = p->heat.hist_max;
	o->vapour = p->vapour.enabled;
	o->dv = p->vapour.diffusivity;
	o->sct = p->vapour.sct;
	o->rh_in = p->vapour.rh_in;
	o->aw = p->vapour.aw;
	o->skin = p->vapour.skin;
	return FC_OK;
}

double fc_heat_psat(double t)
{
	/* Magnus form over water, Alduchov & Eskridge (1996), -40..50 degC */
	return 610.94 * exp(17.625 * t / (t + 243.04));
}

double fc_heat_vapour_density(double rh, double t)
{
	return rh * fc_heat_psat(t) / (HEAT_RV * (t + 273.15));
}

void fc_heat_result_destroy(fc_heat_result **p)
{
	if (!p || !*p)
		return;
	fc_heat_result *r = *p;
	fc_free(r->body);
	fc_free(r->tri_start);
	fc_free(r->tri_q);
	fc_free(r->tri_h);
	fc_free(r->tri_j);
	fc_free(r->tri_hm);
	fc_free(r->tri_area);
	fc_free(r->mesh);
	fc_free(r->hist);
	fc_free(r->hist_count);
	fc_grid_free(&r->T);
	fc_grid_free(&r->rhov);
	fc_free(r);
	*p = NULL;
}

/* what the scalar hook needs */
typedef struct heat_hook {
	const fc_ib *ib;
	const double *phi_w;  /* per body */
	const double *phi_l;  /* per link: the wall value it sees */
	double *coef;         /* per link: D / theta (after the skin) */
	double *conv;         /* per link: mass flux into the fluid cell */
	double skin_g;        /* rho / r_skin [kg m^-2 s^-1], 0: none */
	fc_heat_wall_fn wall; /* wall law, NULL: laminar links */
	void *wall_user;
	double pr;            /* molecular Prandtl or Schmidt number */
	double floor;         /* least fraction of D / theta under the law */
} heat_hook;

static fc_status scalar_hook(void *user, fc_flow *f, fc_flow_eq *eq)
{
	heat_hook *h = user;
	FC_TRY(fc_ib_scalar_apply(h->ib, eq, h->phi_w, h->coef, h->conv));
	{
		/* the link's own wall value in place of its body's */
		int n;
		const fc_ib_link *l = fc_ib_scalar_links(h->ib, &n);
		for (int q = 0; q < n; q++) {
			double d = h->phi_l[q] - h->phi_w[l[q].body];
			eq->b[l[q].P] += (h->coef[q] + fmax(h->conv[q], 0.0)) * d;
		}
	}
	if (h->wall) {
		/* the wall law's conductance in place of the laminar D/theta */
		const fc_grid *g = fc_flow_grid(f);
		int n;
		const fc_ib_link *l = fc_ib_scalar_links(h->ib, &n);
		for (int q = 0; q < n; q++) {
			double L, A;
			fc_ib_scalar_link_geom(g, &l[q], &L, &A);
			double y = l[q].theta * L;
			/* never below the fraction `floor` of the laminar link,
			 * as for momentum */
			double c = fmax(h->wall(h->wall_user, &l[q], y, h->pr) * A / y,
			                h->floor * h->coef[q]);
			if (!isfinite(c))
				c = h->coef[q];
			long P = l[q].P;
			eq->ap[P] += c - h->coef[q];
			eq->b[P] += (c - h->coef[q]) * h->phi_l[q];
			h->coef[q] = c;
		}
	}
	if (h->skin_g > 0) {
		/* skin in series with the link: 1/c' = 1/c + 1/(g A) */
		const fc_grid *g = fc_flow_grid(f);
		int n;
		const fc_ib_link *l = fc_ib_scalar_links(h->ib, &n);
		for (int q = 0; q < n; q++) {
			long P = l[q].P;
			double L, A;
			fc_ib_scalar_link_geom(g, &l[q], &L, &A);
			double c = h->coef[q];
			double cs = 1.0 / (1.0 / c + 1.0 / (h->skin_g * A));
			eq->ap[P] += cs - c;
			eq->b[P] += (cs - c) * h->phi_l[q];
			h->coef[q] = cs;
		}
	}
	return FC_OK;
}

/* Heat (or vapour) carried out through the box sides relative to phi_in:
 * convection plus diffusion at value sides. [kg/s x phi] */
static double side_outflow(fc_flow *f, const fc_flow_scalar_opts *so,
                           const double *phi, double phi_in)
{
	const fc_grid *g = fc_flow_grid(f);
	const fc_flow_opts *fo = fc_flow_options(f);
	const long st[3] = {1, g->sx, (long)g->sx * g->sy};
	double tot = 0, mnet = 0, mabs = 0;
	for (int a = 0; a < 3; a++) {
		const double *u = fc_flow_get(f, (fc_flow_var)a);
		for (int s = 0; s < 2; s++) {
			if (!g->phys[a][s])
				continue;
			fc_scalar_bc_type t = so->bc[a][s];
			if (t == FC_SBC_AUTO)
				t = fo->bc[a][s].type == FC_BC_INLET ?
				            FC_SBC_VALUE : FC_SBC_ZERO_GRADIENT;
			int ta = a == 0 ? 1 : 0, tb = a == 2 ? 1 : 2;
			int ia = s ? g->n[a] - 1 : 0;
			for (int q = 0; q < g->n[tb]; q++)
				for (int r = 0; r < g->n[ta]; r++) {
					int id[3];
					id[a] = ia;
					id[ta] = r;
					id[tb] = q;
					long P = (long)FC_IDX_RAW(g, id[0], id[1], id[2]);
					long F = s ? P + st[a] : P;
					double A = g->dx[ta][r] * g->dx[tb][q];
					double un = (s ? 1 : -1) * u[F];
					double m = fo->rho * un * A;
					double pf = t == FC_SBC_VALUE ? so->bc_value[a][s] :
					                                phi[P];
					if (m < 0 && t != FC_SBC_VALUE)
						pf = phi[P]; /* backflow at zero gradient */
					tot += m * (pf - phi_in);
					mnet += m;
					mabs += fabs(m);
					if (t == FC_SBC_VALUE) {
						double gam = so->gamma_field ?
						                     so->gamma_field[P] : so->gamma;
						tot += gam * A * (phi[P] - so->bc_value[a][s]) /
						       (0.5 * g->dx[a][ia]);
					}
				}
		}
	}
	double sums[3] = {tot, mnet, mabs};
	fc_grid_sum(g, sums, 3);
	fc_log(FC_LOG_DEBUG, "heat: net mass flux out of the box %.3e of %.3e kg/s",
	       sums[1], 0.5 * sums[2]);
	return sums[0];
}

/* Triangle centroids binned on a uniform grid over a body. */
typedef struct tri_bins {
	fc_vec3 lo;
	double h;
	int n[3];
	int *start, *list;
	fc_vec3 *cent;
} tri_bins;

static void bins_free(tri_bins *b)
{
	fc_free(b->start);
	fc_free(b->list);
	fc_free(b->cent);
}

static int bin_of(const tri_bins *b, fc_vec3 x, int id[3])
{
	double v[3] = {x.x - b->lo.x, x.y - b->lo.y, x.z - b->lo.z};
	for (int a = 0; a < 3; a++) {
		id[a] = (int)floor(v[a] / b->h);
		if (id[a] < 0)
			id[a] = 0;
		if (id[a] >= b->n[a])
			id[a] = b->n[a] - 1;
	}
	return (id[2] * b->n[1] + id[1]) * b->n[0] + id[0];
}

static fc_status bins_make(const fc_mesh *m, double h, tri_bins *b)
{
	memset(b, 0, sizeof *b);
	fc_vec3 lo, hi;
	fc_mesh_bounds(m, &lo, &hi);
	b->lo = lo;
	double l[3] = {hi.x - lo.x, hi.y - lo.y, hi.z - lo.z};
	/* bins of the kernel's width, or wider where the mesh spans more
	 * than 512 of them along an axis, or where there would be more than
	 * 2^20 bins and four times as many as triangles (a body much larger
	 * than the cells: a flat wall's sphere) */
	long nb;
	for (;; h *= 2) {
		int fits = 1;
		nb = 1;
		for (int a = 0; a < 3; a++) {
			double na = floor(l[a] / h) + 1;
			fits = fits && na <= 512;
			b->n[a] = fits ? (int)na : 1;
			nb *= b->n[a];
		}
		if (fits && (nb <= 1L << 20 || nb <= 4L * m->nt + 64))
			break;
	}
	b->h = h;
	b->start = fc_calloc((size_t)nb + 1, sizeof *b->start);
	b->list = fc_malloc((size_t)m->nt, sizeof *b->list);
	b->cent = fc_malloc((size_t)m->nt, sizeof *b->cent);
	FC_CHECK(b->start && b->list && b->cent, FC_ERR_NOMEM,
	         "heat: out of memory");
	int id[3];
	for (int t = 0; t < m->nt; t++) {
		fc_vec3 c = fc_v3_scale(fc_v3_add(fc_v3_add(m->v[m->t[3 * t]],
		                                            m->v[m->t[3 * t + 1]]),
		                                  m->v[m->t[3 * t + 2]]),
		                        1.0 / 3);
		b->cent[t] = c;
		b->start[bin_of(b, c, id) + 1]++;
	}
	for (long q = 0; q < nb; q++)
		b->start[q + 1] += b->start[q];
	int *fill = fc_calloc((size_t)nb, sizeof *fill);
	FC_CHECK(fill, FC_ERR_NOMEM, "heat: out of memory");
	for (int t = 0; t < m->nt; t++) {
		int q = bin_of(b, b->cent[t], id);
		b->list[b->start[q] + fill[q]++] = t;
	}
	fc_free(fill);
	return FC_OK;
}

/* The conservative Gaussian kernel of width sigma about a link's wall
 * point xw over the triangles near it (weights x area, normalised; the
 * nearest triangle when none lies within 2 sigma). With `acc`, spread the
 * flow Q over them; with `val`, return the weighted mean of val (the
 * adjoint: a wall value seen by the link). */
static double kernel(const tri_bins *b, const double *area, fc_vec3 xw,
                     double sigma, double Q, double *acc, const double *val)
{
	int id[3];
	bin_of(b, xw, id);
	int r = (int)ceil(2 * sigma / b->h);
	double wsum = 0, wv = 0;
	int best = -1;
	double bestd = 1e300;
	for (int pass = 0; pass < (acc ? 2 : 1); pass++) {
		for (int dk = -r; dk <= r; dk++)
			for (int dj = -r; dj <= r; dj++)
				for (int di = -r; di <= r; di++) {
					int x = id[0] + di, y = id[1] + dj, z = id[2] + dk;
					if (x < 0 || y < 0 || z < 0 || x >= b->n[0] ||
					    y >= b->n[1] || z >= b->n[2])
						continue;
					int q = (z * b->n[1] + y) * b->n[0] + x;
					for (int e = b->start[q]; e < b->start[q + 1]; e++) {
						int t = b->list[e];
						double d2 = fc_v3_norm2(fc_v3_sub(b->cent[t], xw));
						if (d2 < bestd) {
							bestd = d2;
							best = t;
						}
						if (d2 > 4 * sigma * sigma)
							continue;
						double w = exp(-d2 / (sigma * sigma)) * area[t];
						if (pass == 0) {
							wsum += w;
							if (val)
								wv += w * val[t];
						} else {
							acc[t] += Q * w / wsum;
						}
					}
				}
		if (pass == 0 && !(wsum > 0)) {
			if (best < 0)
				return 0;
			if (acc)
				acc[best] += Q;
			return val ? val[best] : 0;
		}
	}
	return val ? wv / wsum : 0;
}

static double link_len(const fc_grid *g, const fc_ib_link *l)
{
	double L, A;
	fc_ib_scalar_link_geom(g, l, &L, &A);
	return L;
}

/* The range of T over the fluid cells (all ranks) and where its largest
 * value lies. */
static void air_range(const fc_grid *g, const fc_ib *ib, const double *T,
                      double *tmin, double *tmax, double at[3])
{
	const unsigned char *cls = fc_ib_cell_class(ib);
	double lo = INFINITY, hi = -INFINITY;
	at[0] = at[1] = at[2] = 0;
	for (int k = 0; k < g->n[2]; k++)
		for (int j = 0; j < g->n[1]; j++)
			for (int i = 0; i < g->n[0]; i++) {
				size_t P = FC_IDX(g, i, j, k);
				if (cls && cls[P])
					continue;
				lo = fmin(lo, T[P]);
				if (T[P] > hi) {
					hi = T[P];
					at[0] = g->xc[0][i];
					at[1] = g->xc[1][j];
					at[2] = g->xc[2][k];
				}
			}
	double mm[2] = {-lo, hi};
	fc_grid_max(g, mm, 2);
	*tmin = -mm[0];
	*tmax = mm[1];
}

/* How far a monitored flow q may still move, relative to its size, from its
 * values at the checks so far (every 10 iterations; q[n-1] the newest): two
 * successive changes over `span` checks, d0 then d1. Changes of one sign
 * that shrink by a factor r leave a geometric tail d1 r/(1 - r); changes of
 * alternating sign are a cycle (the limiter of the convection scheme can
 * keep one of a few iterations at a residual of ~1e-9), whose amplitude is
 * |d1|; changes that do not shrink may go on (infinite) unless they are
 * already below `tol`, where they are the same cycle seen at another
 * phase. */
static double tail_estimate(const double *q, int n, int span, double tol)
{
	if (n < 2 * span + 1)
		return HUGE_VAL;
	double q2 = q[n - 1], q1 = q[n - 1 - span], q0 = q[n - 1 - 2 * span];
	double d1 = q2 - q1, d0 = q1 - q0, scale = fabs(q2);
	if (!(scale > 0))
		return 0;
	double a1 = fabs(d1) / scale;
	if (a1 <= 1e-13) /* at round-off */
		return 0;
	if (d1 * d0 < 0)
		return a1;
	double r = fabs(d1) / fabs(d0);
	if (r < 1)
		return a1 * r / (1 - r);
	return a1 < tol ? a1 : HUGE_VAL;
}

fc_status fc_heat_solve(fc_flow *f, const fc_ib *ib, const fc_heat_opts *o,
                        fc_heat_result **out)
{
	FC_CHECK(f && ib && o && out, FC_ERR_ARG, "heat: missing argument");
	FC_CHECK(o->k > 0 && o->cp > 0 && o->prt > 0 && o->max_iter >= 1 &&
	                 o->sweeps >= 1 && o->nbins >= 1 && o->hist_max > 0 &&
	                 o->krylov >= 0 && o->precond >= FC_SPRECOND_AUTO &&
	                 o->precond <= FC_SPRECOND_PFMG &&
	                 (o->krylov == 0 ||
	                  (o->krylov_rtol > 0 && o->krylov_rtol < 1)),
	         FC_ERR_ARG, "heat: properties and counts must be positive");
	FC_CHECK(o->scheme >= -1 && o->scheme <= (int)FC_SCHEME_LAST,
	         FC_ERR_ARG, "heat: unknown convection scheme %d", o->scheme);
	FC_CHECK(o->tri_t_wall || fabs(o->t_fruit - o->t_in) > 1e-9, FC_ERR_ARG,
	         "heat: fruit and inlet temperatures are equal (%g degC): h "
	         "is undefined", o->t_in);
	FC_CHECK(!o->vapour || (o->dv > 0 && o->sct > 0 && o->rh_in >= 0 &&
	                        o->rh_in <= 1 && o->aw >= 0 && o->aw <= 1 &&
	                        o->skin >= 0),
	         FC_ERR_ARG, "heat: vapour parameters out of range");
	*out = NULL;
	if (o->project) {
		double c0, c1;
		FC_TRY(fc_flow_project(f, 1e-9, &c0, &c1));
		if (c1 < c0)
			fc_log(o->quiet ? FC_LOG_DEBUG : FC_LOG_INFO,
			       "heat: the flow's continuity residual %.2e made "
			       "%.2e by a projection", c0, c1);
	}
	const fc_grid *g = fc_flow_grid(f);
	const fc_flow_opts *fo = fc_flow_options(f);
	int nb = fc_ib_body_count(ib), nl;
	const fc_ib_link *links = fc_ib_scalar_links(ib, &nl);
	fc_status s = FC_OK;
	fc_heat_result *r = fc_calloc(1, sizeof *r);
	FC_CHECK(r, FC_ERR_NOMEM, "heat: out of memory");
	double *conv = NULL;
	double *gt = NULL, *gv = NULL, *coef_t = NULL, *coef_v = NULL,
	       *phiw_t = NULL, *phiw_v = NULL, *lq = NULL, *lj = NULL,
	       *lw_t = NULL, *lw_v = NULL;
	tri_bins *bins = NULL;
	r->nbody = nb;
	r->body = fc_calloc((size_t)(nb > 0 ? nb : 1), sizeof *r->body);
	r->tri_start = fc_calloc((size_t)nb + 1, sizeof *r->tri_start);
	r->mesh = fc_calloc((size_t)(nb > 0 ? nb : 1), sizeof *r->mesh);
	coef_t = fc_calloc((size_t)(nl > 0 ? nl : 1), sizeof *coef_t);
	coef_v = fc_calloc((size_t)(nl > 0 ? nl : 1), sizeof *coef_v);
	conv = fc_calloc((size_t)(nl > 0 ? nl : 1), sizeof *conv);
	phiw_t = fc_calloc((size_t)(nb > 0 ? nb : 1), sizeof *phiw_t);
	phiw_v = fc_calloc((size_t)(nb > 0 ? nb : 1), sizeof *phiw_v);
	lq = fc_calloc((size_t)(nl > 0 ? nl : 1), sizeof *lq);
	lj = fc_calloc((size_t)(nl > 0 ? nl : 1), sizeof *lj);
	lw_t = fc_calloc((size_t)(nl > 0 ? nl : 1), sizeof *lw_t);
	lw_v = fc_calloc((size_t)(nl > 0 ? nl : 1), sizeof *lw_v);
	bins = fc_calloc((size_t)(nb > 0 ? nb : 1), sizeof *bins);
	FC_CHECK_GOTO(s, r->body && r->tri_start && r->mesh && coef_t && coef_v &&
	                  phiw_t && phiw_v && lq && lj && conv && lw_t && lw_v &&
	                  bins,
	              FC_ERR_NOMEM, fail, "heat: out of memory");
	for (int b = 0; b < nb; b++) {
		r->mesh[b] = fc_ib_body_mesh(ib, b);
		r->tri_start[b + 1] = r->tri_start[b] + r->mesh[b]->nt;
		r->body[b].id = fc_ib_body_id(ib, b);
	}
	r->ntri_total = r->tri_start[nb];
	size_t nt = (size_t)(r->ntri_total > 0 ? r->ntri_total : 1);
	r->tri_q = fc_calloc(nt, sizeof(double));
	r->tri_h = fc_calloc(nt, sizeof(double));
	r->tri_j = fc_calloc(nt, sizeof(double));
	r->tri_hm = fc_calloc(nt, sizeof(double));
	r->tri_area = fc_calloc(nt, sizeof(double));
	r->nbins = o->nbins;
	r->hist_max = o->hist_max;
	r->hist = fc_calloc((size_t)o->nbins, sizeof(double));
	r->hist_count = fc_calloc((size_t)o->nbins, sizeof(double));
	FC_CHECK_GOTO(s, r->tri_q && r->tri_h && r->tri_j && r->tri_hm &&
	                  r->tri_area && r->hist && r->hist_count,
	              FC_ERR_NOMEM, fail, "heat: out of memory");
	FC_TRY_GOTO(s, fc_grid_alloc(g, &r->T), fail);
	FC_TRY_GOTO(s, fc_grid_alloc(g, &gt), fail);
	for (int b = 0; b < nb; b++) {
		const fc_mesh *m = r->mesh[b];
		double *ar = r->tri_area + r->tri_start[b];
		double A = 0;
		for (int t = 0; t < m->nt; t++) {
			ar[t] = fc_mesh_tri_area(m, t);
			A += ar[t];
		}
		r->body[b].area = A;
	}
	{
		/* per body bins of the triangles, the largest link length as
		 * bin size */
		double hmax = 0;
		for (int l = 0; l < nl; l++)
			hmax = fmax(hmax, link_len(g, &links[l]));
		for (int b = 0; b < nb && nl > 0; b++)
			FC_TRY_GOTO(s, bins_make(r->mesh[b], hmax, &bins[b]), fail);
	}
	/* wall temperatures: of the body, and of each link */
	for (int b = 0; b < nb; b++) {
		phiw_t[b] = o->t_fruit;
		if (o->tri_t_wall && r->body[b].area > 0) {
			double sa = 0;
			for (int t = r->tri_start[b]; t < r->tri_start[b + 1]; t++)
				sa += r->tri_area[t] * o->tri_t_wall[t];
			phiw_t[b] = sa / r->body[b].area;
		}
	}
	double tw_lo = o->tri_t_wall ? (double)INFINITY : o->t_fruit;
	double tw_hi = o->tri_t_wall ? -(double)INFINITY : o->t_fruit;
	for (int l = 0; l < nl; l++) {
		int b = links[l].body;
		lw_t[l] = phiw_t[b];
		if (o->tri_t_wall)
			lw_t[l] = kernel(&bins[b], r->tri_area + r->tri_start[b],
			                 links[l].xw, link_len(g, &links[l]), 0, NULL,
			                 o->tri_t_wall + r->tri_start[b]);
		tw_lo = fmin(tw_lo, lw_t[l]);
		tw_hi = fmax(tw_hi, lw_t[l]);
	}
	{
		/* over all ranks: the bounds of the maximum principle below */
		double mm[2] = {-tw_lo, tw_hi};
		fc_grid_max(g, mm, 2);
		tw_lo = -mm[0];
		tw_hi = mm[1];
		if (!(tw_lo <= tw_hi)) /* no link anywhere */
			tw_lo = tw_hi = o->t_fruit;
	}
	/* diffusivities: molecular + mu_t / Pr_t, mu_t = mu_eff - mu */
	const double *mu = fc_flow_get(f, FC_FLOW_MU);
	for (size_t q = 0; q < g->ntot; q++) {
		double mut = fmax(mu[q] - fo->mu, 0.0);
		gt[q] = o->k / o->cp + mut / o->prt;
	}
	double rho = fo->rho;
	double phi_in_v = 0;
	if (o->vapour) {
		FC_TRY_GOTO(s, fc_grid_alloc(g, &r->rhov), fail);
		FC_TRY_GOTO(s, fc_grid_alloc(g, &gv), fail);
		for (size_t q = 0; q < g->ntot; q++) {
			double mut = fmax(mu[q] - fo->mu, 0.0);
			gv[q] = rho * o->dv + mut / o->sct;
		}
		phi_in_v = fc_heat_vapour_density(o->rh_in, o->t_in) / rho;
	}
	for (int b = 0; b < nb; b++)
		phiw_v[b] = o->aw * fc_heat_vapour_density(1.0, phiw_t[b]) / rho;
	for (int l = 0; l < nl; l++)
		lw_v[l] = o->aw * fc_heat_vapour_density(1.0, lw_t[l]) / rho;
	fc_flow_scalar_opts st, sv;
	fc_flow_scalar_opts_default(&st);
	st.gamma_field = gt;
	st.sweeps = o->sweeps;
	st.scheme = o->scheme < 0 ? fo->scheme : (fc_flow_scheme)o->scheme;
	for (int a = 0; a < 3; a++)
		for (int si = 0; si < 2; si++)
			st.bc_value[a][si] = o->t_in;
	heat_hook ht = {ib, phiw_t, lw_t, coef_t, conv, 0, o->wall_gamma, o->wall_user,
	                fo->mu * o->cp / o->k, o->wall_floor};
	st.hook = scalar_hook;
	st.user = &ht;
	st.krylov_maxit = o->krylov;
	st.krylov_rtol = o->krylov_rtol;
	st.precond = o->precond;
	sv = st;
	sv.gamma_field = gv;
	for (int a = 0; a < 3; a++)
		for (int si = 0; si < 2; si++)
			sv.bc_value[a][si] = phi_in_v;
	heat_hook hv = {ib, phiw_v, lw_v, coef_v, conv, o->skin > 0 ? rho / o->skin : 0,
	                o->wall_gamma, o->wall_user, fo->mu / (rho * o->dv),
	                o->wall_floor};
	sv.user = &hv;
	/* the bounds of the maximum principle */
	double lo = fmin(o->t_in, tw_lo), hi = fmax(o->t_in, tw_hi);
	double span = hi - lo, tmin, tmax, at[3];
	int it;
	double rt, rv, dq;
	enum { QHIST = 21 };
	const int qe = o->q_every > 0 ? o->q_every : 10;
	double qh[4][QHIST];
	int nq;
again:
	if (o->t_start)
		memcpy(r->T, o->t_start, g->ntot * sizeof *r->T);
	else
		fc_grid_fill(g, r->T, o->t_in);
	if (o->vapour)
		fc_grid_fill(g, r->rhov, phi_in_v);
	rt = 1;
	rv = 0;
	dq = HUGE_VAL;
	nq = 0;
	st.relax = sv.relax = 1.0;
	double r_stall = HUGE_VAL;
	for (it = 0; it < o->max_iter; it++) {
		FC_TRY_GOTO(s, fc_flow_scalar_solve(f, &st, r->T, &rt), fail);
		if (o->vapour)
			FC_TRY_GOTO(s, fc_flow_scalar_solve(f, &sv, r->rhov, &rv), fail);
		int bad = !isfinite(rt) || !isfinite(rv);
		if (!bad && (it + 1) % 50 == 0) {
			air_range(g, ib, r->T, &tmin, &tmax, at);
			bad = !(tmin >= lo - span && tmax <= hi + span);
		}
		if (bad && !st.bounded) {
			/* the conservative form has no bounded solution where the
			 * flow's mass fluxes do not balance: drop the sinks */
			FC_WARN("heat: the solve is unbounded on this flow (its mass "
			        "fluxes do not balance yet, iteration %d); solved again "
			        "with the continuity sinks dropped: the heat balance "
			        "then carries the flow's continuity error", it);
			st.bounded = sv.bounded = 1;
			goto again;
		}
		FC_CHECK_GOTO(s, isfinite(rt) && isfinite(rv), FC_ERR_DIVERGED, fail,
		              "heat: the scalar solve gave NaN at iteration %d", it);
		/* a residual that stops falling above the tolerance is a cycle
		 * of the convection limiter (x_A -> x_B -> x_A, seen as the same
		 * residual at every check): under-relaxing the updates breaks
		 * it, and leaves the converged solution as it is */
		if ((it + 1) % 50 == 0) {
			double rn = fmax(rt, rv);
			/* ... or below it, where the fruit's flows do not settle
			 * (the cycle then shows in them) */
			int open = rn >= o->tol || dq >= o->qtol;
			if (open && rn > 0.9 * r_stall && st.relax > 0.55) {
				st.relax = sv.relax = st.relax - 0.15;
				fc_log(FC_LOG_DEBUG, "heat: the residual %.3e stalled "
				       "(%.3e 50 iterations before): relaxation %.2f",
				       rn, r_stall, st.relax);
			}
			r_stall = rn;
		}
		/* the normalised residual alone stops too early where diffusion
		 * dominates (a closed corner of a box): also require the heat
		 * and vapour flows of the fruit to stay put, sampled every
		 * q_every iterations (10 by default) */
		if ((it + 1) % qe == 0) {
			if (o->monitor && (it + 1) % 10 == 0)
				o->monitor(o->monitor_user, it + 1, o->max_iter, rt, rv);
			double qn[2] = {0, 0};
			for (int l = 0; l < nl; l++) {
				qn[0] += coef_t[l] * (lw_t[l] - r->T[links[l].P]) +
				         conv[l] * lw_t[l];
				if (o->vapour)
					qn[1] += coef_v[l] * (lw_v[l] - r->rhov[links[l].P]);
			}
			fc_grid_sum(g, qn, 2);
			/* both ends of the balances: the fruit's flows and the air's
			 * (the outflows, which settle last where the air downstream
			 * of the fruit converges slowly) */
			double qa[2] = {side_outflow(f, &st, r->T, o->t_in),
			                o->vapour ? side_outflow(f, &sv, r->rhov,
			                                         phi_in_v) :
			                            0.0};
			/* the newest QHIST values at the checks; the estimate of the
			 * remaining change from changes over 10 and, once there are
			 * enough, over 100 iterations (a slow mode under a small
			 * cycle only shows over the longer span) */
			if (nq == QHIST) {
				for (int q = 0; q < 4; q++)
					memmove(qh[q], qh[q] + 1, (QHIST - 1) * sizeof qh[q][0]);
				nq--;
			}
			qh[0][nq] = qn[0];
			qh[1][nq] = qn[1];
			qh[2][nq] = qa[0];
			qh[3][nq] = qa[1];
			nq++;
			fc_log(FC_LOG_DEBUG, "heat: iteration %d: heat out of the fruit "
			       "%.10g, through the sides %.10g; vapour %.10g, %.10g; "
			       "residual %.3e", it + 1, qn[0] * o->cp, qa[0] * o->cp,
			       qn[1], qa[1], rt);
			dq = 0;
			for (int q = 0; q < 4; q++) {
				if (!o->vapour && (q & 1))
					continue;
				dq = fmax(dq, tail_estimate(qh[q], nq, 1, o->qtol));
				if (nq == QHIST)
					dq = fmax(dq, tail_estimate(qh[q], nq, 10, o->qtol));
			}
			if (rt < o->tol && rv < o->tol && dq < o->qtol)
				break;
		}
	}
	r->iterations = it;
	r->bounded = st.bounded;
	r->res_t = rt;
	r->res_v = rv;
	/* the maximum principle: a bounded solution lies between the inlet
	 * and the fruit temperatures; outside it the flow under it was not
	 * converged enough (or the scheme not bounded) */
	air_range(g, ib, r->T, &tmin, &tmax, at);
	/* out of bounds after a solve that its cap stopped: the heat's own
	 * iterate (heat.max_iter too small), not the flow; no second solve */
	const int unconverged = rt >= o->tol || rv >= o->tol || dq >= o->qtol;
	const int capped = it >= o->max_iter && unconverged;
	if (!(tmin >= lo - 0.05 * span && tmax <= hi + 0.05 * span) &&
	    !st.bounded && !capped) {
		FC_WARN("heat: the solution left [%g, %g] degC (%.3g .. %.3g) on "
		        "this flow; solved again with the continuity sinks "
		        "dropped: the heat balance then carries the flow's "
		        "continuity error", lo, hi, tmin, tmax);
		st.bounded = sv.bounded = 1;
		goto again;
	}
	if (!(tmin >= lo - 0.05 * span && tmax <= hi + 0.05 * span))
		FC_WARN("heat: the air temperature overshoots [%g, %g] degC "
		        "(%.3g .. %.3g; the highest at x, y, z = %.4g, %.4g, %.4g m)",
		        lo, hi, tmin, tmax, at[0], at[1], at[2]);
	if (!(tmin >= lo - span && tmax <= hi + span)) {
		s = capped ? FC_FAIL(FC_ERR_DIVERGED, "heat: the air temperature "
		                     "left [%g, %g] degC (%.3g .. %.3g) when "
		                     "heat.max_iter = %d stopped the solve "
		                     "unconverged (residuals %.2e, %.2e): raise "
		                     "heat.max_iter",
		                     lo, hi, tmin, tmax, o->max_iter, rt, rv) :
		             FC_FAIL(FC_ERR_DIVERGED, "heat: the air temperature "
		                     "left [%g, %g] degC (%.3g .. %.3g): the flow "
		                     "under it is not converged enough (raise "
		                     "flow.max_iter)",
		                     lo, hi, tmin, tmax);
		goto fail;
	}
	if (!o->quiet && unconverged)
		FC_WARN("heat: not converged in %d iterations (residuals %.2e, "
		        "%.2e, estimated remaining change of the heat and vapour "
		        "flows "
		        "%.2e)", it, rt, rv, dq);
	/* one last assembly fills the link coefficients of the final field
	 * (the hook ran with the last iterate; the coefficients do not
	 * depend on the field) */
	/* link fluxes [W] and [kg/s] */
	double qf = 0, mf = 0;
	for (int l = 0; l < nl; l++) {
		const fc_ib_link *k = &links[l];
		double ci = fmax(conv[l], 0.0), co = fmin(conv[l], 0.0);
		lq[l] = o->cp * (coef_t[l] * (lw_t[l] - r->T[k->P]) +
		                 ci * (lw_t[l] - o->t_in) +
		                 co * (r->T[k->P] - o->t_in));
		qf += lq[l];
		if (o->vapour) {
			lj[l] = coef_v[l] * (lw_v[l] - r->rhov[k->P]) +
			        ci * (lw_v[l] - phi_in_v) +
			        co * (r->rhov[k->P] - phi_in_v);
			mf += lj[l];
		}
		r->body[k->body].q += lq[l];
		r->body[k->body].m += lj[l];
	}
	fc_grid_sum(g, &qf, 1);
	fc_grid_sum(g, &mf, 1);
	/* balances */
	r->heat.fruit = qf;
	r->heat.air = o->cp * side_outflow(f, &st, r->T, o->t_in);
	r->heat.imbalance = fabs(qf) > 0 ? (qf - r->heat.air) / qf : 0;
	if (o->vapour) {
		r->vapour.fruit = mf;
		r->vapour.air = side_outflow(f, &sv, r->rhov, phi_in_v);
		r->vapour.imbalance = fabs(mf) > 0 ? (mf - r->vapour.air) / mf : 0;
	}
	/* to the triangles */
	for (int b = 0; b < nb; b++) {
		double *aq = r->tri_q + r->tri_start[b];
		double *aj = r->tri_j + r->tri_start[b];
		const double *ar = r->tri_area + r->tri_start[b];
		for (int l = 0; l < nl; l++) {
			if (links[l].body != b)
				continue;
			double sig = link_len(g, &links[l]);
			kernel(&bins[b], ar, links[l].xw, sig, lq[l], aq, NULL);
			if (o->vapour)
				kernel(&bins[b], ar, links[l].xw, sig, lj[l], aj, NULL);
		}
	}
	/* every rank spread its own links: the flows of the bodies and of
	 * their triangles are the sums over the ranks */
	if (g->nranks > 1) {
		double *bq = fc_malloc((size_t)(2 * nb) + 1, sizeof *bq);
		FC_CHECK_GOTO(s, bq, FC_ERR_NOMEM, fail, "heat: out of memory");
		for (int b = 0; b < nb; b++) {
			bq[2 * b] = r->body[b].q;
			bq[2 * b + 1] = r->body[b].m;
		}
		fc_grid_sum(g, bq, 2 * nb);
		for (int b = 0; b < nb; b++) {
			r->body[b].q = bq[2 * b];
			r->body[b].m = bq[2 * b + 1];
		}
		fc_free(bq);
		fc_grid_sum(g, r->tri_q, r->ntri_total);
		if (o->vapour)
			fc_grid_sum(g, r->tri_j, r->ntri_total);
	}
	/* h = q / (T_w - T_in) per triangle, with its own T_w when given;
	 * body and overall means as flow over the integral of the
	 * difference (the plain area mean for an isothermal surface) */
	double At = 0, Qt = 0, Mt = 0, DTt = 0, DRt = 0;
	for (int b = 0; b < nb; b++) {
		fc_heat_body *bd = &r->body[b];
		bd->hmin = 1e300;
		bd->hmax = -1e300;
		double sdt = 0, sdr = 0;
		for (int t = r->tri_start[b]; t < r->tri_start[b + 1]; t++) {
			double a = r->tri_area[t];
			double tw = o->tri_t_wall ? o->tri_t_wall[t] : o->t_fruit;
			double dT = tw - o->t_in;
			double drv = o->aw * fc_heat_vapour_density(1.0, tw) -
			             rho * phi_in_v;
			r->tri_q[t] /= a > 0 ? a : 1;
			r->tri_j[t] /= a > 0 ? a : 1;
			r->tri_h[t] = fabs(dT) > 1e-12 ? r->tri_q[t] / dT : 0;
			r->tri_hm[t] = fabs(drv) > 0 ? r->tri_j[t] / drv : 0;
			bd->hmin = fmin(bd->hmin, r->tri_h[t]);
			bd->hmax = fmax(bd->hmax, r->tri_h[t]);
			sdt += a * dT;
			sdr += a * drv;
		}
		bd->h = fabs(sdt) > 0 ? bd->q / sdt : 0;
		bd->hm = o->vapour && fabs(sdr) > 0 ? bd->m / sdr : 0;
		At += bd->area;
		Qt += bd->q;
		Mt += bd->m;
		DTt += sdt;
		DRt += sdr;
	}
	r->area = At;
	r->q = Qt;
	r->m = Mt;
	r->h_mean = fabs(DTt) > 0 ? Qt / DTt : 0;
	r->hm_mean = o->vapour && fabs(DRt) > 0 ? Mt / DRt : 0;
	/* histogram of h / mean */
	if (r->h_mean > 0) {
		double wa = 0, wc = 0;
		for (int t = 0; t < r->ntri_total; t++) {
			int bi = (int)(r->tri_h[t] / r->h_mean / o->hist_max * o->nbins);
			if (bi < 0)
				bi = 0;
			if (bi >= o->nbins)
				bi = o->nbins - 1;
			r->hist[bi] += r->tri_area[t];
			r->hist_count[bi] += 1;
			wa += r->tri_area[t];
			wc += 1;
		}
		for (int bi = 0; bi < o->nbins; bi++) {
			r->hist[bi] /= wa;
			r->hist_count[bi] /= wc;
		}
	}
	if (r->rhov)
		for (size_t q = 0; q < g->ntot; q++)
			r->rhov[q] *= rho;
	fc_grid_free(&gt);
	fc_grid_free(&gv);
	fc_free(coef_t);
	fc_free(coef_v);
	fc_free(conv);
	fc_free(phiw_t);
	fc_free(phiw_v);
	fc_free(lq);
	fc_free(lj);
	fc_free(lw_t);
	fc_free(lw_v);
	for (int b = 0; b < nb && bins; b++)
		bins_free(&bins[b]);
	fc_free(bins);
	*out = r;
	return FC_OK;
fail:
	fc_grid_free(&gt);
	fc_grid_free(&gv);
	fc_free(coef_t);
	fc_free(coef_v);
	fc_free(conv);
	fc_free(phiw_t);
	fc_free(phiw_v);
	fc_free(lq);
	fc_free(lj);
	fc_free(lw_t);
	fc_free(lw_v);
	for (int b = 0; b < nb && bins; b++)
		bins_free(&bins[b]);
	fc_free(bins);
	fc_heat_result_destroy(&r);
	return s;
}

fc_status fc_heat_resolve(fc_flow *f, const fc_ib *ib, const fc_heat_opts *o,
                          const double *tri_t_wall, double *T,
                          fc_heat_result **out)
{
	FC_CHECK(o && T && tri_t_wall, FC_ERR_ARG, "heat: missing argument");
	fc_heat_opts oc = *o;
	oc.tri_t_wall = tri_t_wall;
	oc.t_start = T;
	FC_TRY(fc_heat_solve(f, ib, &oc, out));
	memcpy(T, (*out)->T, fc_flow_grid(f)->ntot * sizeof *T);
	return FC_OK;
}

/* ------------------------------------------------------------------ output */

fc_status fc_heat_write_vtp(const fc_heat_result *r, const char *path)
{
	fc_mesh *all;
	int nv = 0;
	for (int b = 0; b < r->nbody; b++)
		nv += r->mesh[b]->nv;
	FC_TRY(fc_mesh_create(nv > 0 ? nv : 1,
	                      r->ntri_total > 0 ? r->ntri_total : 1, &all));
	fc_status s = FC_OK;
	size_t nt = (size_t)(r->ntri_total > 0 ? r->ntri_total : 1);
	double *hn = fc_calloc(nt, sizeof *hn), *id = fc_calloc(nt, sizeof *id);
	FC_CHECK_GOTO(s, hn && id, FC_ERR_NOMEM, done, "heat: out of memory");
	for (int b = 0; b < r->nbody; b++) {
		FC_TRY_GOTO(s, fc_mesh_append(all, r->mesh[b], fc_quat_identity(),
		                              fc_v3(0, 0, 0)), done);
		for (int t = r->tri_start[b]; t < r->tri_start[b + 1]; t++) {
			hn[t] = r->h_mean > 0 ? r->tri_h[t] / r->h_mean : 0;
			id[t] = r->body[b].id;
		}
	}
	fc_vtk_array arr[6] = {{"q", 1, r->tri_q}, {"h", 1, r->tri_h},
	                       {"h_norm", 1, hn}, {"j", 1, r->tri_j},
	                       {"hm", 1, r->tri_hm}, {"body", 1, id}};
	s = fc_vtp_write(all, path, arr, 6, NULL, 0);
done:
	fc_free(hn);
	fc_free(id);
	fc_mesh_destroy(&all);
	return s;
}

fc_status fc_heat_write_table(const fc_heat_result *r, const char *csv_path)
{
	char tmp[4200];
	snprintf(tmp, sizeof tmp, "%s.tmp", csv_path);
	FILE *fp = fopen(tmp, "w");
	FC_CHECK(fp, FC_ERR_IO, "heat: cannot write %s", tmp);
	fprintf(fp, "id,area_m2,q_W,h_W_m2K,hmin_W_m2K,hmax_W_m2K,"
	            "moisture_kg_s,hm_m_s\n");
	for (int b = 0; b < r->nbody; b++) {
		const fc_heat_body *d = &r->body[b];
		fprintf(fp, "%d,%.8g,%.8g,%.8g,%.8g,%.8g,%.8g,%.8g\n", d->id,
		        d->area, d->q, d->h, d->hmin, d->hmax, d->m, d->hm);
	}
	int bad = ferror(fp);
	bad |= fclose(fp) != 0;
	FC_CHECK(!bad && rename(tmp, csv_path) == 0, FC_ERR_IO,
	         "heat: cannot write %s", csv_path);
	return FC_OK;
}

fc_status fc_heat_write_histogram(const fc_heat_result *r, const char *path)
{
	FILE *fp = fopen(path, "w");
	FC_CHECK(fp, FC_ERR_IO, "heat: cannot write %s", path);
	fprintf(fp, "bin_lo\tbin_hi\tfreq_area\tfreq_count\n");
	for (int b = 0; b < r->nbins; b++)
		fprintf(fp, "%.6g\t%.6g\t%.8g\t%.8g\n", r->hist_max * b / r->nbins,
		        r->hist_max * (b + 1) / r->nbins, r->hist[b],
		        r->hist_count[b]);
	FC_CHECK(fclose(fp) == 0, FC_ERR_IO, "heat: cannot write %s", path);
	return FC_OK;
}
