/* Line Gauss-Seidel, along x or in alternating directions.
 *
 * A sweep solves lines along x (and with `adi`, then along y and z), each time
 * exactly (Thomas algorithm) with the values off the line fixed:
 *  - x lines: zebra order, lines of one colour ((j + k) even or odd in
 *    global indices) at once, the other colour fixed;
 *  - y lines: all the lines of one z-plane at once, vectorised across x
 *    (so that memory is read in x rows), planes in zebra order of k;
 *  - z lines: likewise, all the lines of one y-row at once, rows in zebra
 *    order of j.
 * x lines carry convection along the airflow, y and z lines cross-stream
 * diffusion. (In the duct benchmark extra x sweeps paid more than y and
 * z lines, so x lines alone are the default.) Nothing
 * depends on the thread count; with several ranks the lines are cut at
 * block boundaries (so the iterates, not the converged solution, depend
 * on the decomposition along the direction of the lines). */
#include "flow/flow_impl.h"

#include <math.h>
#include <string.h>

#ifdef FC_HAVE_OPENMP
#include <omp.h>
#endif

static inline double *thread_scratch(fc_flow *f, size_t need)
{
	int t = 0;
#ifdef FC_HAVE_OPENMP
	t = omp_get_thread_num();
#endif
	(void)need;
	return f->scratch + (size_t)t * f->scratch_per_thread;
}

/* x lines of one colour, over the runs of seg (NULL: whole lines). */
static void sweep_x(fc_flow *f, double *x, const int lo[3], const int hi[3],
                    int colour, const fc_lineseg *seg)
{
	const fc_grid *g = f->g;
	const long s1 = g->sx, s2 = (long)g->sx * g->sy;
	const int nj = hi[1] - lo[1], nk = hi[2] - lo[2];
	const long nlines = (long)nj * nk;
	const int ni = hi[0] - lo[0];
	const double *ap = f->ap, *b = f->b;
	const double *a0 = f->an[0], *a1 = f->an[1], *a2 = f->an[2],
	             *a3 = f->an[3], *a4 = f->an[4], *a5 = f->an[5];
	const int par0 = (g->off[1] + g->off[2]) & 1;
#pragma omp parallel if (nlines * ni > f->omp_min / 2)
	{
		double *Pc = thread_scratch(f, 2 * (size_t)ni);
		double *Qc = Pc + ni;
#pragma omp for schedule(static)
		for (long L = 0; L < nlines; L++) {
			int j = lo[1] + (int)(L % nj);
			int k = lo[2] + (int)(L / nj);
			if (((j + k + par0) & 1) != colour)
				continue;
			int whole[2];
			const int *run;
			const long nrun = fc_lineseg_line(seg, L, whole, ni, &run);
			for (long r0 = 0; r0 < nrun; r0++) {
				/* one run [i0, i1) of the line, its ends' neighbours
				 * fixed (the line's ghosts or blocked faces) */
				const int i0 = run[2 * r0], m = run[2 * r0 + 1] - i0;
				long base = (long)FC_IDX_RAW(g, lo[0] + i0, j, k);
				const double *xs = x + base - s1, *xn = x + base + s1,
				             *xb = x + base - s2, *xt = x + base + s2;
				double *xl = x + base;
				double Pm = 0, Qm = x[base - 1];
				for (int i = 0; i < m; i++) {
					long P = base + i;
					double r = b[P] + a2[P] * xs[i] + a3[P] * xn[i] +
					           a4[P] * xb[i] + a5[P] * xt[i];
					double w = a0[P];
					double den = ap[P] - w * Pm;
					double e = a1[P];
					if (i == m - 1) {
						r += e * xl[m];
						e = 0;
					}
					double inv = 1.0 / den;
					Pm = e * inv;
					Qm = (r + w * Qm) * inv;
					Pc[i] = Pm;
					Qc[i] = Qm;
				}
				double nx = Qc[m - 1];
				xl[m - 1] = nx;
				for (int i = m - 2; i >= 0; i--) {
					nx = Qc[i] + Pc[i] * nx;
					xl[i] = nx;
				}
			}
		}
	}
}

/* Lines along axis a (1: y, 2: z) of one colour of the other axis c: all
 * the lines of one c-layer are solved together, vectorised over i. */
static void sweep_yz(fc_flow *f, double *x, const int lo[3], const int hi[3],
                     int a, int colour)
{
	const fc_grid *g = f->g;
	const long st[3] = {1, g->sx, (long)g->sx * g->sy};
	const int c = a == 1 ? 2 : 1;
	const long sa = st[a], s_c = st[c];
	const int ni = hi[0] - lo[0], na = hi[a] - lo[a], nc = hi[c] - lo[c];
	if (ni <= 0 || na <= 0 || nc <= 0)
		return;
	const double *ap = f->ap, *b = f->b;
	/* along-line neighbours am (low) and ap_ (high); the others */
	const double *am = f->an[2 * a], *aq = f->an[2 * a + 1];
	const double *o0 = f->an[0], *o1 = f->an[1], *oc0 = f->an[2 * c],
	             *oc1 = f->an[2 * c + 1];
	const int par0 = g->off[c] & 1;
#pragma omp parallel if ((long)ni * na * nc > f->omp_min / 2)
	{
		double *Pc = thread_scratch(f, 2 * (size_t)ni * na);
		double *Qc = Pc + (size_t)ni * na;
#pragma omp for schedule(static)
		for (int q = lo[c]; q < hi[c]; q++) {
			if (((q + par0) & 1) != colour)
				continue;
			for (int m = 0; m < na; m++) {
				int id[3];
				id[0] = lo[0];
				id[a] = lo[a] + m;
				id[c] = q;
				const long base = (long)FC_IDX_RAW(g, id[0], id[1], id[2]);
				double *restrict P_ = Pc + (size_t)m * ni;
				double *restrict Q_ = Qc + (size_t)m * ni;
				const double *restrict Pp = m ? P_ - ni : NULL;
				const double *restrict Qp = m ? Q_ - ni : NULL;
				const int first = m == 0, last = m == na - 1;
				for (int i = 0; i < ni; i++) {
					long P = base + i;
					double r = b[P] + o0[P] * x[P - 1] + o1[P] * x[P + 1] +
					           oc0[P] * x[P - s_c] + oc1[P] * x[P + s_c];
					double w = am[P], e = aq[P];
					double pm = first ? 0.0 : Pp[i];
					double qm = first ? x[P - sa] : Qp[i];
					if (last) {
						r += e * x[P + sa];
						e = 0;
					}
					double inv = 1.0 / (ap[P] - w * pm);
					P_[i] = e * inv;
					Q_[i] = (r + w * qm) * inv;
				}
			}
			/* back substitution, row by row */
			for (int m = na - 1; m >= 0; m--) {
				int id[3];
				id[0] = lo[0];
				id[a] = lo[a] + m;
				id[c] = q;
				const long base = (long)FC_IDX_RAW(g, id[0], id[1], id[2]);
				const double *restrict P_ = Pc + (size_t)m * ni;
				const double *restrict Q_ = Qc + (size_t)m * ni;
				double *restrict xr = x + base;
				if (m == na - 1) {
					for (int i = 0; i < ni; i++)
						xr[i] = Q_[i];
				} else {
					const double *restrict xu = x + base + sa;
					for (int i = 0; i < ni; i++)
						xr[i] = Q_[i] + P_[i] * xu[i];
				}
			}
		}
	}
}

static fc_status exchange(fc_flow *f, fc_grid_loc loc, double *x)
{
	const fc_grid *g = f->g;
	if (g->nranks > 1)
		for (int a = 0; a < 3; a++)
			FC_TRY(fc_grid_halo_axis(g, loc, x, a));
	return FC_OK;
}

fc_status fc_flow_line_sweeps(fc_flow *f, fc_grid_loc loc, double *x,
                              const int lo[3], const int hi[3], int sweeps)
{
	return fc_flow_line_sweeps_runs(f, loc, x, lo, hi, sweeps, NULL);
}

fc_status fc_flow_line_sweeps_runs(fc_flow *f, fc_grid_loc loc, double *x,
                                   const int lo[3], const int hi[3],
                                   int sweeps, const fc_lineseg *seg)
{
	for (int a = 0; a < 3; a++)
		if (hi[a] <= lo[a])
			return FC_OK;
	for (int sw = 0; sw < sweeps; sw++) {
		for (int colour = 0; colour < 2; colour++) {
			sweep_x(f, x, lo, hi, colour, seg);
			FC_TRY(exchange(f, loc, x));
		}
		for (int a = 1; a < 3 && f->o.adi; a++) {
			if (hi[a] - lo[a] < 2)
				continue; /* a line of one is the x solve again */
			for (int colour = 0; colour < 2; colour++) {
				sweep_yz(f, x, lo, hi, a, colour);
				FC_TRY(exchange(f, loc, x));
			}
		}
	}
	return FC_OK;
}

/* ------------------------------------------------------------------ GMRES */

/* y = A x over [lo, hi) (a_P x_P - sum a_nb x_nb); x's halo must be
 * current. */
void fc_flow_matvec(fc_flow *f, const double *x, double *y, const int lo[3],
                    const int hi[3])
{
	const fc_grid *g = f->g;
	const long s1 = g->sx, s2 = (long)g->sx * g->sy;
	const int nj = hi[1] - lo[1], nk = hi[2] - lo[2], ni = hi[0] - lo[0];
	const long nlines = (long)nj * nk;
	const double *ap = f->ap, *a0 = f->an[0], *a1 = f->an[1],
	             *a2 = f->an[2], *a3 = f->an[3], *a4 = f->an[4],
	             *a5 = f->an[5];
#pragma omp parallel for schedule(static) if (nlines * ni > f->omp_min)
	for (long L = 0; L < nlines; L++) {
		int j = lo[1] + (int)(L % nj), k = lo[2] + (int)(L / nj);
		long base = (long)FC_IDX_RAW(g, lo[0], j, k);
		for (int i = 0; i < ni; i++) {
			long P = base + i;
			y[P] = ap[P] * x[P] -
			       (a0[P] * x[P - 1] + a1[P] * x[P + 1] +
			        a2[P] * x[P - s1] + a3[P] * x[P + s1] +
			        a4[P] * x[P - s2] + a5[P] * x[P + s2]);
		}
	}
}

/* x.y over [lo, hi) and all ranks; per line and then in line order, so
 * that any thread count gives the same digits */
fc_status fc_flow_dot(fc_flow *f, const double *x, const double *y,
                      const int lo[3], const int hi[3], double *out)
{
	const fc_grid *g = f->g;
	const int nj = hi[1] - lo[1], nk = hi[2] - lo[2], ni = hi[0] - lo[0];
	const long nlines = (long)nj * nk;
	FC_TRY(fc_flow_partial(f, (size_t)nlines, 1));
	double *part = f->partial;
#pragma omp parallel for schedule(static) if (nlines * ni > f->omp_min)
	for (long L = 0; L < nlines; L++) {
		int j = lo[1] + (int)(L % nj), k = lo[2] + (int)(L / nj);
		long base = (long)FC_IDX_RAW(g, lo[0], j, k);
		double sum = 0;
		for (int i = 0; i < ni; i++)
			sum += x[base + i] * y[base + i];
		part[L] = sum;
	}
	fc_flow_partial_sum(f, (size_t)nlines, 1, out);
	return FC_OK;
}

/* z = M^-1 r: `sweeps` line sweeps on A z = r from z = 0 */
static fc_status precond(fc_flow *f, fc_grid_loc loc, const double *r,
                         double *z, const int lo[3], const int hi[3],
                         int sweeps)
{
	double *b = f->b;
	memset(z, 0, f->g->ntot * sizeof *z);
	f->b = (double *)r;
	fc_status s = fc_flow_line_sweeps(f, loc, z, lo, hi, sweeps);
	f->b = b;
	if (s == FC_OK)
		s = exchange(f, loc, z);
	return s;
}

fc_status fc_flow_gmres(fc_flow *f, fc_grid_loc loc, double *x,
                        const int lo[3], const int hi[3], int sweeps, int m,
                        double rtol, int *iters, double *rel)
{
	const fc_grid *g = f->g;
	*iters = 0;
	*rel = 0;
	for (int a = 0; a < 3; a++)
		if (hi[a] <= lo[a])
			return FC_OK;
	FC_CHECK(m >= 1, FC_ERR_ARG, "flow: GMRES needs at least one iteration");
	if (f->nkv < m + 2) {
		/* the basis v_1 .. v_{m+1} and a work vector */
		for (int q = 0; q < f->nkv; q++)
			fc_grid_free(&f->kv[q]);
		fc_free(f->kv);
		f->nkv = 0;
		f->kv = fc_calloc((size_t)m + 2, sizeof *f->kv);
		FC_CHECK(f->kv, FC_ERR_NOMEM, "flow: out of memory");
		f->nkv = m + 2; /* freed by fc_flow_destroy, also when cut short */
		for (int q = 0; q < m + 2; q++)
			FC_TRY(fc_grid_alloc(g, &f->kv[q]));
	}
	double **V = f->kv, *w = f->kv[m + 1];
	/* Hessenberg matrix (column-major, (m + 1) x m), Givens rotations,
	 * the rotated right-hand side */
	double *H = fc_calloc((size_t)(m + 1) * (size_t)m + 3 * (size_t)(m + 1),
	                      sizeof *H);
	FC_CHECK(H, FC_ERR_NOMEM, "flow: out of memory");
	double *cs = H + (size_t)(m + 1) * m, *sn = cs + m + 1, *gv = sn + m + 1;
	const size_t n = g->ntot;
	fc_status st = FC_OK;
	FC_TRY_GOTO(st, exchange(f, loc, x), done);
	fc_flow_matvec(f, x, V[0], lo, hi);
	for (size_t q = 0; q < n; q++)
		V[0][q] = f->b[q] - V[0][q];
	double d;
	FC_TRY_GOTO(st, fc_flow_dot(f, V[0], V[0], lo, hi, &d), done);
	double beta = sqrt(d);
	if (!(beta > 0) || !isfinite(beta))
		goto done;
	for (size_t q = 0; q < n; q++)
		V[0][q] /= beta;
	gv[0] = beta;
	int k = 0;
	double res = beta;
	while (k < m) {
		/* w = A M^-1 v_k, orthogonalised against the basis (modified
		 * Gram-Schmidt) */
		FC_TRY_GOTO(st, precond(f, loc, V[k], w, lo, hi, sweeps), done);
		fc_flow_matvec(f, w, V[k + 1], lo, hi);
		double *vn = V[k + 1], *h = H + (size_t)k * (m + 1);
		for (int i = 0; i <= k; i++) {
			FC_TRY_GOTO(st, fc_flow_dot(f, vn, V[i], lo, hi, &d), done);
			h[i] = d;
			for (size_t q = 0; q < n; q++)
				vn[q] -= h[i] * V[i][q];
		}
		FC_TRY_GOTO(st, fc_flow_dot(f, vn, vn, lo, hi, &d), done);
		h[k + 1] = sqrt(d);
		if (h[k + 1] > 0)
			for (size_t q = 0; q < n; q++)
				vn[q] /= h[k + 1];
		/* the earlier rotations on the new column, and its own */
		for (int i = 0; i < k; i++) {
			double t = cs[i] * h[i] + sn[i] * h[i + 1];
			h[i + 1] = -sn[i] * h[i] + cs[i] * h[i + 1];
			h[i] = t;
		}
		double r = hypot(h[k], h[k + 1]);
		cs[k] = r > 0 ? h[k] / r : 1;
		sn[k] = r > 0 ? h[k + 1] / r : 0;
		h[k] = r;
		h[k + 1] = 0;
		gv[k + 1] = -sn[k] * gv[k];
		gv[k] *= cs[k];
		res = fabs(gv[k + 1]);
		k++;
		if (!(res > rtol * beta) || !(r > 0))
			break;
	}
	/* y from the triangle, x += M^-1 (V y) */
	for (int i = k - 1; i >= 0; i--) {
		double t = gv[i];
		for (int j = i + 1; j < k; j++)
			t -= H[(size_t)j * (m + 1) + i] * gv[j];
		double hii = H[(size_t)i * (m + 1) + i];
		gv[i] = fabs(hii) > 0 ? t / hii : 0;
	}
	memset(w, 0, n * sizeof *w);
	for (int i = 0; i < k; i++)
		for (size_t q = 0; q < n; q++)
			w[q] += gv[i] * V[i][q];
	FC_TRY_GOTO(st, precond(f, loc, w, V[0], lo, hi, sweeps), done);
	for (size_t q = 0; q < n; q++)
		x[q] += V[0][q];
	FC_TRY_GOTO(st, exchange(f, loc, x), done);
	*iters = k;
	*rel = res / beta;
done:
	fc_free(H);
	return st;
}
