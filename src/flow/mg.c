/* A built-in geometric multigrid for the (symmetric) 7-point pressure
 * correction equation on one rank: cell aggregation 2 x 2 x 2 (or
 * semi-coarsening where an axis is short), Galerkin coarse operators
 * scaled by 1/2 (which makes them the rediscretised operators of the
 * Laplacian), red-black Gauss-Seidel smoothing, one symmetric V-cycle as
 * the preconditioner of conjugate gradients. It is the fallback when
 * hypre is not built in, and an option otherwise. */
#include "flow/flow_impl.h"

#include <string.h>

#define MG_MAX_LEVELS 24

typedef struct mg_level {
	int n[3];      /* cells */
	int sx, sy;    /* padded extents (one ghost layer) */
	size_t ntot;
	double *ap, *aw, *as, *ab; /* diagonal and low couplings (a_nb >= 0) */
	double *x, *b, *r;
	int f2c[3];    /* coarsening factor to the next level (1 or 2) */
} mg_level;

struct fc_mg {
	const fc_grid *g;
	int nl;
	mg_level lv[MG_MAX_LEVELS];
	double *p, *q, *z, *sol, *res; /* PCG vectors on level 0 */
	double *part;      /* per-plane partial sums */
};

#define LI(l, i, j, k) \
	((((size_t)(k) + 1) * (size_t)(l)->sy + (size_t)(j) + 1) * (size_t)(l)->sx + (size_t)(i) + 1)

static fc_status level_alloc(mg_level *l, const int n[3])
{
	memcpy(l->n, n, sizeof l->n);
	l->sx = n[0] + 2;
	l->sy = n[1] + 2;
	l->ntot = (size_t)l->sx * l->sy * (n[2] + 2);
	double **arr[] = {&l->ap, &l->aw, &l->as, &l->ab, &l->x, &l->b, &l->r};
	for (int q = 0; q < 7; q++)
		FC_CALLOC(*arr[q], l->ntot);
	return FC_OK;
}

static void level_free(mg_level *l)
{
	double **arr[] = {&l->ap, &l->aw, &l->as, &l->ab, &l->x, &l->b, &l->r};
	for (int q = 0; q < 7; q++) {
		fc_free(*arr[q]);
		*arr[q] = NULL;
	}
}

void fc_mg_destroy(fc_mg **mp)
{
	if (!mp || !*mp)
		return;
	fc_mg *m = *mp;
	for (int l = 0; l < m->nl; l++)
		level_free(&m->lv[l]);
	fc_free(m->p);
	fc_free(m->q);
	fc_free(m->z);
	fc_free(m->sol);
	fc_free(m->res);
	fc_free(m->part);
	fc_free(m);
	*mp = NULL;
}

fc_status fc_mg_create(const fc_grid *g, fc_mg **out)
{
	*out = NULL;
	fc_mg *m;
	FC_CALLOC(m, 1);
	m->g = g;
	int n[3] = {g->n[0], g->n[1], g->n[2]};
	fc_status st = FC_OK;
	for (;;) {
		mg_level *l = &m->lv[m->nl];
		FC_TRY_GOTO(st, level_alloc(l, n), fail);
		m->nl++;
		double cells = (double)n[0] * n[1] * n[2];
		int nn[3], any = 0;
		for (int a = 0; a < 3; a++) {
			l->f2c[a] = n[a] >= 4 ? 2 : 1;
			nn[a] = (n[a] + l->f2c[a] - 1) / l->f2c[a];
			any |= l->f2c[a] > 1;
		}
		if (!any || cells <= 64 || m->nl == MG_MAX_LEVELS)
			break;
		memcpy(n, nn, sizeof n);
	}
	size_t n0 = m->lv[0].ntot;
	m->p = fc_calloc(n0, sizeof(double));
	m->q = fc_calloc(n0, sizeof(double));
	m->z = fc_calloc(n0, sizeof(double));
	m->sol = fc_calloc(n0, sizeof(double));
	m->res = fc_calloc(n0, sizeof(double));
	m->part = fc_calloc((size_t)m->lv[0].n[2] * m->lv[0].n[1] + 1,
	                    sizeof(double));
	FC_CHECK_GOTO(st, m->p && m->q && m->z && m->sol && m->res && m->part,
	              FC_ERR_NOMEM, fail,
	              "mg: out of memory");
	*out = m;
	return FC_OK;
fail:
	fc_mg_destroy(&m);
	return st;
}

/* Copy the finest operator from the grid layout. */
static void load_fine(fc_mg *m, const double *ap, double *const an[6])
{
	const fc_grid *g = m->g;
	mg_level *l = &m->lv[0];
	const int ni = l->n[0], nj = l->n[1], nk = l->n[2];
	const long nlines = (long)nj * nk;
#pragma omp parallel for schedule(static) if (nlines * ni > FC_OMP_MIN)
	for (long L = 0; L < nlines; L++) {
		int j = (int)(L % nj), k = (int)(L / nj);
		for (int i = 0; i < ni; i++) {
			size_t P = FC_IDX_RAW(g, i, j, k), q = LI(l, i, j, k);
			l->ap[q] = ap[P];
			l->aw[q] = an[0][P];
			l->as[q] = an[2][P];
			l->ab[q] = an[4][P];
		}
	}
}

/* Galerkin coarse operator of aggregation, scaled by 1/2. */
static void coarsen(const mg_level *f, mg_level *c)
{
	const int *r = f->f2c;
	memset(c->ap, 0, c->ntot * sizeof(double));
	memset(c->aw, 0, c->ntot * sizeof(double));
	memset(c->as, 0, c->ntot * sizeof(double));
	memset(c->ab, 0, c->ntot * sizeof(double));
	for (int k = 0; k < f->n[2]; k++)
		for (int j = 0; j < f->n[1]; j++)
			for (int i = 0; i < f->n[0]; i++) {
				size_t P = LI(f, i, j, k);
				int I = i / r[0], J = j / r[1], K = k / r[2];
				size_t C = LI(c, I, J, K);
				c->ap[C] += f->ap[P];
				/* low couplings: inside the aggregate they cancel
				 * from the diagonal (both directions), across it
				 * they are coarse couplings */
				if (i > 0 && (i - 1) / r[0] == I)
					c->ap[C] -= 2 * f->aw[P];
				else
					c->aw[C] += f->aw[P];
				if (j > 0 && (j - 1) / r[1] == J)
					c->ap[C] -= 2 * f->as[P];
				else
					c->as[C] += f->as[P];
				if (k > 0 && (k - 1) / r[2] == K)
					c->ap[C] -= 2 * f->ab[P];
				else
					c->ab[C] += f->ab[P];
			}
	for (size_t q = 0; q < c->ntot; q++) {
		c->ap[q] *= 0.5;
		c->aw[q] *= 0.5;
		c->as[q] *= 0.5;
		c->ab[q] *= 0.5;
	}
}

fc_status fc_mg_setup(fc_mg *m, const double *ap, double *const an[6])
{
	load_fine(m, ap, an);
	for (int l = 0; l + 1 < m->nl; l++)
		coarsen(&m->lv[l], &m->lv[l + 1]);
	return FC_OK;
}

fc_status fc_mg_update(fc_mg *m, const double *ap, double *const an[6])
{
	load_fine(m, ap, an);
	return FC_OK;
}

/* One red-black Gauss-Seidel half sweep of colour `col` on level l. */
static void rb_half(mg_level *l, int col)
{
	const int ni = l->n[0], nj = l->n[1], nk = l->n[2];
	const long s1 = l->sx, s2 = (long)l->sx * l->sy;
	const long nlines = (long)nj * nk;
	double *x = l->x;
	const double *ap = l->ap, *aw = l->aw, *as = l->as, *ab = l->ab,
	             *b = l->b;
#pragma omp parallel for schedule(static) if (nlines * ni > FC_OMP_MIN)
	for (long L = 0; L < nlines; L++) {
		int j = (int)(L % nj), k = (int)(L / nj);
		int i0 = (j + k + col) & 1;
		for (int i = i0; i < ni; i += 2) {
			long P = (long)LI(l, i, j, k);
			double s = b[P] + aw[P] * x[P - 1] + aw[P + 1] * x[P + 1] +
			           as[P] * x[P - s1] + as[P + s1] * x[P + s1] +
			           ab[P] * x[P - s2] + ab[P + s2] * x[P + s2];
			x[P] = ap[P] > 0 ? s / ap[P] : 0.0;
		}
	}
}

static void residual(mg_level *l)
{
	const int ni = l->n[0], nj = l->n[1], nk = l->n[2];
	const long s1 = l->sx, s2 = (long)l->sx * l->sy;
	const long nlines = (long)nj * nk;
	const double *x = l->x;
#pragma omp parallel for schedule(static) if (nlines * ni > FC_OMP_MIN)
	for (long L = 0; L < nlines; L++) {
		int j = (int)(L % nj), k = (int)(L / nj);
		for (int i = 0; i < ni; i++) {
			long P = (long)LI(l, i, j, k);
			l->r[P] = l->b[P] - l->ap[P] * x[P] + l->aw[P] * x[P - 1] +
			          l->aw[P + 1] * x[P + 1] + l->as[P] * x[P - s1] +
			          l->as[P + s1] * x[P + s1] + l->ab[P] * x[P - s2] +
			          l->ab[P + s2] * x[P + s2];
		}
	}
}

/* Couplings beyond the last cell must be zero (the ghost layer of the
 * coefficient arrays is never written, so it stays zero). */

static void vcycle(fc_mg *m, int lvl)
{
	mg_level *l = &m->lv[lvl];
	memset(l->x, 0, l->ntot * sizeof(double));
	if (lvl == m->nl - 1) {
		for (int s = 0; s < 40; s++) {
			rb_half(l, 0);
			rb_half(l, 1);
		}
		for (int s = 0; s < 40; s++) {
			rb_half(l, 1);
			rb_half(l, 0);
		}
		return;
	}
	for (int s = 0; s < 2; s++) {
		rb_half(l, 0);
		rb_half(l, 1);
	}
	residual(l);
	mg_level *c = &m->lv[lvl + 1];
	memset(c->b, 0, c->ntot * sizeof(double));
	const int *r = l->f2c;
	for (int k = 0; k < l->n[2]; k++)
		for (int j = 0; j < l->n[1]; j++)
			for (int i = 0; i < l->n[0]; i++)
				c->b[LI(c, i / r[0], j / r[1], k / r[2])] +=
				        l->r[LI(l, i, j, k)];
	vcycle(m, lvl + 1);
	for (int k = 0; k < l->n[2]; k++)
		for (int j = 0; j < l->n[1]; j++)
			for (int i = 0; i < l->n[0]; i++)
				l->x[LI(l, i, j, k)] +=
				        c->x[LI(c, i / r[0], j / r[1], k / r[2])];
	for (int s = 0; s < 2; s++) {
		rb_half(l, 1);
		rb_half(l, 0);
	}
}

/* Deterministic dot product over level 0. */
static double dot(fc_mg *m, const double *a, const double *b)
{
	mg_level *l = &m->lv[0];
	const int ni = l->n[0], nj = l->n[1], nk = l->n[2];
	const long nlines = (long)nj * nk;
	double *part = m->part;
#pragma omp parallel for schedule(static) if (nlines * ni > FC_OMP_MIN)
	for (long L = 0; L < nlines; L++) {
		int j = (int)(L % nj), k = (int)(L / nj);
		double s = 0;
		for (int i = 0; i < ni; i++) {
			size_t P = LI(l, i, j, k);
			s += a[P] * b[P];
		}
		part[L] = s;
	}
	double s = 0;
	for (long L = 0; L < nlines; L++)
		s += part[L];
	return s;
}

/* q = A p on level 0. */
static void matvec(fc_mg *m, const double *p, double *q)
{
	mg_level *l = &m->lv[0];
	const int ni = l->n[0], nj = l->n[1], nk = l->n[2];
	const long s1 = l->sx, s2 = (long)l->sx * l->sy;
	const long nlines = (long)nj * nk;
#pragma omp parallel for schedule(static) if (nlines * ni > FC_OMP_MIN)
	for (long L = 0; L < nlines; L++) {
		int j = (int)(L % nj), k = (int)(L / nj);
		for (int i = 0; i < ni; i++) {
			long P = (long)LI(l, i, j, k);
			q[P] = l->ap[P] * p[P] - l->aw[P] * p[P - 1] -
			       l->aw[P + 1] * p[P + 1] - l->as[P] * p[P - s1] -
			       l->as[P + s1] * p[P + s1] - l->ab[P] * p[P - s2] -
			       l->ab[P + s2] * p[P + s2];
		}
	}
}

/* z = M^-1 r: one V-cycle on level 0 with b = r. */
static void precond(fc_mg *m, const double *r, double *z)
{
	mg_level *l = &m->lv[0];
	memcpy(l->b, r, l->ntot * sizeof(double));
	vcycle(m, 0);
	memcpy(z, l->x, l->ntot * sizeof(double));
}

fc_status fc_mg_solve(fc_mg *m, const double *bg, double *xg, double rtol,
                      int maxit, int *iters, double *rel)
{
	const fc_grid *g = m->g;
	mg_level *l = &m->lv[0];
	size_t nt = l->ntot;
	double *sol = m->sol, *r = m->res;
	memset(sol, 0, nt * sizeof(double));
	memset(r, 0, nt * sizeof(double));
	for (int k = 0; k < l->n[2]; k++)
		for (int j = 0; j < l->n[1]; j++)
			for (int i = 0; i < l->n[0]; i++)
				r[LI(l, i, j, k)] = bg[FC_IDX_RAW(g, i, j, k)];
	double bn = sqrt(dot(m, r, r));
	int it = 0;
	double res = 0;
	if (bn > 0) {
		precond(m, r, m->z);
		memcpy(m->p, m->z, nt * sizeof(double));
		double rz = dot(m, r, m->z);
		res = 1;
		while (it < maxit) {
			matvec(m, m->p, m->q);
			double pq = dot(m, m->p, m->q);
			if (!(pq > 0))
				break;
			double alpha = rz / pq;
			for (size_t q = 0; q < nt; q++) {
				sol[q] += alpha * m->p[q];
				r[q] -= alpha * m->q[q];
			}
			it++;
			res = sqrt(dot(m, r, r)) / bn;
			if (res <= rtol)
				break;
			precond(m, r, m->z);
			double rz1 = dot(m, r, m->z);
			double beta = rz1 / rz;
			rz = rz1;
			for (size_t q = 0; q < nt; q++)
				m->p[q] = m->z[q] + beta * m->p[q];
		}
	}
	for (int k = 0; k < l->n[2]; k++)
		for (int j = 0; j < l->n[1]; j++)
			for (int i = 0; i < l->n[0]; i++)
				xg[FC_IDX_RAW(g, i, j, k)] = sol[LI(l, i, j, k)];
	*iters = it;
	*rel = res;
	return FC_OK;
}
