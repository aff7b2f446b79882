/* Rectilinear grids: node coordinates, stretching, decomposition, fields. */
#include "grid/grid_impl.h"

#include <math.h>
#include <string.h>

static const char axis_name[3] = {'x', 'y', 'z'};

void fc_grid_opts_default(fc_grid_opts *o)
{
	memset(o, 0, sizeof *o);
	for (int a = 0; a < 3; a++) {
		o->n[a] = 16;
		o->lo[a] = 0.0;
		o->len[a] = 1.0;
		o->stretch[a] = 1.0;
	}
}

/* Growth factor q of a geometric axis of n cells with ratio R between the
 * last and the first (or, symmetric, the middle and the end) cell. */
static double growth(int n, double ratio, int symmetric)
{
	int m = symmetric ? (n + 1) / 2 : n; /* cells from an end to the middle */
	if (m <= 1)
		return 1.0;
	return pow(ratio, 1.0 / (m - 1));
}

/* Node coordinates of one axis: n + 1 values from lo to lo + len. */
static void axis_nodes(int n, double lo, double len, double ratio,
                       int symmetric, double *x)
{
	if (fc_close(ratio, 1.0, 1e-14, 0) || n == 1) {
		for (int i = 0; i <= n; i++)
			x[i] = lo + len * i / n;
		x[n] = lo + len;
		return;
	}
	double q = growth(n, ratio, symmetric);
	/* widths: w_i = q^i (one-sided) or q^min(i, n-1-i) (symmetric) */
	double total = 0;
	for (int i = 0; i < n; i++) {
		int e = symmetric ? (i < n - 1 - i ? i : n - 1 - i) : i;
		total += pow(q, e);
	}
	x[0] = lo;
	double s = 0;
	for (int i = 0; i < n; i++) {
		int e = symmetric ? (i < n - 1 - i ? i : n - 1 - i) : i;
		s += pow(q, e);
		x[i + 1] = lo + len * s / total;
	}
	x[n] = lo + len;
}

fc_status fc_grid_check(const fc_grid_opts *o)
{
	FC_CHECK(o, FC_ERR_ARG, "grid: no options");
	double cells = 1;
	for (int a = 0; a < 3; a++) {
		char c = axis_name[a];
		FC_CHECK(o->n[a] >= 1, FC_ERR_ARG,
		         "grid.n%c = %d: a grid needs at least one cell along %c",
		         c, o->n[a], c);
		FC_CHECK(o->n[a] <= 1 << 24, FC_ERR_ARG,
		         "grid.n%c = %d: more than 2^24 cells along one axis", c,
		         o->n[a]);
		cells *= o->n[a];
		FC_CHECK(o->ranks[a] >= 0 && o->ranks[a] <= o->n[a], FC_ERR_ARG,
		         "grid.ranks_%c = %d: between 0 (automatic) and the %d "
		         "cells along %c", c, o->ranks[a], o->n[a], c);
		if (o->nodes[a]) {
			const double *x = o->nodes[a];
			for (int i = 0; i <= o->n[a]; i++)
				FC_CHECK(isfinite(x[i]) &&
				                 (i == 0 || x[i] > x[i - 1]),
				         FC_ERR_ARG,
				         "grid: node %d along %c (%g) is not finite "
				         "or not above the previous one", i, c,
				         x[i]);
			continue;
		}
		FC_CHECK(isfinite(o->lo[a]), FC_ERR_ARG,
		         "grid.%c0 = %g is not finite", c, o->lo[a]);
		FC_CHECK(isfinite(o->len[a]) && o->len[a] > 0, FC_ERR_ARG,
		         "grid.l%c = %g: the box size must be positive", c,
		         o->len[a]);
		double r = o->stretch[a];
		FC_CHECK(isfinite(r) && r > 0, FC_ERR_ARG,
		         "grid.stretch_%c = %g: the stretching ratio (%s cell "
		         "width) must be a positive number; 1 is uniform", c, r,
		         o->symmetric[a] ? "middle/end" : "last/first");
		double q = growth(o->n[a], r, o->symmetric[a]);
		double qq = q >= 1 ? q : 1 / q;
		FC_CHECK(qq <= FC_GRID_MAX_GROWTH * (1 + 1e-12), FC_ERR_ARG,
		         "grid.stretch_%c = %g over %d cells makes consecutive "
		         "cells grow by a factor %.3g; at most %g is accepted "
		         "(use more cells or a smaller ratio)", c, r, o->n[a],
		         qq, FC_GRID_MAX_GROWTH);
	}
	FC_CHECK(cells < 9.2e18, FC_ERR_ARG, "grid: %.3g cells overflow",
	         cells);
	FC_CHECK(o->nranks >= 0, FC_ERR_ARG, "grid: nranks = %d", o->nranks);
	return FC_OK;
}

/* Ghost-extended node coordinate g of an axis with global nodes X[0..N]:
 * mirrored about the boundary so that ghost cells copy the widths of the
 * boundary cells. */
static double node_ext(const double *X, int N, int g)
{
	if (g < 0)
		return 2 * X[0] - node_ext(X, N, -g);
	if (g > N)
		return 2 * X[N] - node_ext(X, N, 2 * N - g);
	return X[g];
}

/* Split n cells into d blocks: block b gets n/d (+1 for the first n%d). */
static void split(int n, int d, int b, int *off, int *len)
{
	int q = n / d, r = n % d;
	*len = q + (b < r ? 1 : 0);
	*off = b * q + (b < r ? b : r);
}

/* Process grid for p ranks: the factorisation with the least halo area,
 * x cuts weighted eight times (they break the x lines of the momentum
 * smoother). Every block keeps at least FC_NG + 1 cells along a cut axis. */
static int choose_dims(const int n[3], const int fixed[3], int p, int dims[3])
{
	double best = -1;
	for (int d0 = 1; d0 <= p; d0++) {
		if (p % d0 || (fixed[0] && d0 != fixed[0]))
			continue;
		for (int d1 = 1; d1 <= p / d0; d1++) {
			if ((p / d0) % d1 || (fixed[1] && d1 != fixed[1]))
				continue;
			int d2 = p / d0 / d1;
			if (fixed[2] && d2 != fixed[2])
				continue;
			int d[3] = {d0, d1, d2};
			int ok = 1;
			for (int a = 0; a < 3; a++)
				if (d[a] > 1 && n[a] / d[a] < FC_NG + 1)
					ok = 0;
			if (!ok)
				continue;
			double area = 8.0 * (d0 - 1) * n[1] * n[2] +
			              (double)(d1 - 1) * n[0] * n[2] +
			              (double)(d2 - 1) * n[0] * n[1];
			if (best < 0 || area < best) {
				best = area;
				memcpy(dims, d, sizeof d);
			}
		}
	}
	return best >= 0;
}

fc_status fc_grid_create(const fc_grid_opts *o, fc_grid **out)
{
	*out = NULL;
	FC_TRY(fc_grid_check(o));
	FC_TRY(fc_grid_mpi_init());
	fc_grid *g;
	FC_CALLOC(g, 1);
	fc_status st = FC_OK;
	g->par = fc_calloc(1, sizeof *g->par);
	FC_CHECK_GOTO(st, g->par, FC_ERR_NOMEM, fail, "grid: out of memory");
	for (int a = 0; a < 3; a++)
		g->gn[a] = o->n[a];
	int world = fc_grid_world_size();
	int p = o->nranks > 0 && o->nranks < world ? o->nranks : world;
	FC_CHECK_GOTO(st, choose_dims(g->gn, o->ranks, p, g->dims), FC_ERR_ARG,
	              fail,
	              "grid: %d ranks cannot split %d x %d x %d cells into "
	              "blocks of at least %d cells per cut axis%s", p,
	              g->gn[0], g->gn[1], g->gn[2], FC_NG + 1,
	              o->ranks[0] || o->ranks[1] || o->ranks[2] ?
	                      " with the given grid.ranks_*" : "");
	FC_TRY_GOTO(st, fc_grid_par_setup(g, o), fail);
	/* global nodes, kept for files and hashes */
	uint64_t h = FC_HASH_INIT;
	for (int a = 0; a < 3; a++) {
		int N = g->gn[a];
		g->par->gnodes[a] = fc_malloc((size_t)N + 1, sizeof(double));
		FC_CHECK_GOTO(st, g->par->gnodes[a], FC_ERR_NOMEM, fail,
		              "grid: out of memory");
		if (o->nodes[a])
			memcpy(g->par->gnodes[a], o->nodes[a],
			       ((size_t)N + 1) * sizeof(double));
		else
			axis_nodes(N, o->lo[a], o->len[a], o->stretch[a],
			           o->symmetric[a], g->par->gnodes[a]);
		g->glo[a] = g->par->gnodes[a][0];
		g->ghi[a] = g->par->gnodes[a][N];
		h = fc_hash_bytes(h, g->par->gnodes[a],
		                  ((size_t)N + 1) * sizeof(double));
	}
	g->par->node_hash = h;
	if (!g->active) {
		*out = g;
		return FC_OK;
	}
	for (int a = 0; a < 3; a++) {
		split(g->gn[a], g->dims[a], g->coords[a], &g->off[a], &g->n[a]);
		g->phys[a][0] = g->coords[a] == 0;
		g->phys[a][1] = g->coords[a] == g->dims[a] - 1;
	}
	g->sx = g->n[0] + 2 * FC_NG + 1;
	g->sy = g->n[1] + 2 * FC_NG + 1;
	g->sz = g->n[2] + 2 * FC_NG + 1;
	g->ntot = (size_t)g->sx * (size_t)g->sy * (size_t)g->sz;
	for (int a = 0; a < 3; a++) {
		int s = g->n[a] + 2 * FC_NG + 1;
		double *blk = fc_malloc(4 * (size_t)s, sizeof(double));
		FC_CHECK_GOTO(st, blk, FC_ERR_NOMEM, fail, "grid: out of memory");
		g->x[a] = blk + FC_NG;
		g->xc[a] = blk + s + FC_NG;
		g->dx[a] = blk + 2 * s + FC_NG;
		g->dxc[a] = blk + 3 * s + FC_NG;
		const double *X = g->par->gnodes[a];
		int N = g->gn[a], n = g->n[a];
		for (int i = -FC_NG; i <= n + FC_NG; i++)
			g->x[a][i] = node_ext(X, N, g->off[a] + i);
		for (int i = -FC_NG; i < n + FC_NG; i++) {
			g->xc[a][i] = 0.5 * (g->x[a][i] + g->x[a][i + 1]);
			g->dx[a][i] = g->x[a][i + 1] - g->x[a][i];
		}
		g->xc[a][n + FC_NG] = g->x[a][n + FC_NG] + 0.5 * g->dx[a][n + FC_NG - 1];
		g->dx[a][n + FC_NG] = g->dx[a][n + FC_NG - 1];
		g->dxc[a][-FC_NG] = g->dx[a][-FC_NG];
		for (int i = -FC_NG + 1; i <= n + FC_NG; i++)
			g->dxc[a][i] = g->xc[a][i] - g->xc[a][i - 1];
	}
	*out = g;
	return FC_OK;
fail:
	fc_grid_destroy(&g);
	return st;
}

void fc_grid_destroy(fc_grid **gp)
{
	if (!gp || !*gp)
		return;
	fc_grid *g = *gp;
	for (int a = 0; a < 3; a++)
		if (g->x[a])
			fc_free(g->x[a] - FC_NG);
	if (g->par) {
		fc_grid_par_free(g);
		for (int a = 0; a < 3; a++)
			fc_free(g->par->gnodes[a]);
		fc_free(g->par->buf);
		fc_free(g->par);
	}
	fc_free(g);
	*gp = NULL;
}

fc_status fc_grid_alloc(const fc_grid *g, double **out)
{
	size_t n = g->ntot ? g->ntot : 1;
#ifdef NDEBUG
	*out = fc_calloc(n, sizeof(double));
#else
	*out = fc_malloc(n, sizeof(double));
#endif
	FC_CHECK(*out, FC_ERR_NOMEM,
	         "out of memory allocating a field of %zu doubles (%.1f MiB)",
	         n, (double)n * 8 / 1048576.0);
#ifndef NDEBUG
	for (size_t i = 0; i < n; i++)
		(*out)[i] = NAN;
#endif
	return FC_OK;
}

void fc_grid_free(double **p)
{
	if (!p)
		return;
	fc_free(*p);
	*p = NULL;
}

void fc_grid_fill(const fc_grid *g, double *a, double v)
{
	long n = (long)g->ntot;
#pragma omp parallel for schedule(static) if (n > 32768)
	for (long i = 0; i < n; i++)
		a[i] = v;
}

void fc_grid_owned(const fc_grid *g, fc_grid_loc loc, int lo[3], int hi[3])
{
	for (int a = 0; a < 3; a++) {
		lo[a] = 0;
		hi[a] = g->n[a] + ((int)loc == a && g->phys[a][1] ? 1 : 0);
	}
}
