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

/* x lines of one colour. */
static void sweep_x(fc_flow *f, double *x, const int lo[3], const int hi[3],
                    int colour)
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
			long base = (long)FC_IDX_RAW(g, lo[0], j, k);
			const double *xs = x + base - s1, *xn = x + base + s1,
			             *xb = x + base - s2, *xt = x + base + s2;
			double *xl = x + base;
			double Pm = 0, Qm = x[base - 1];
			for (int i = 0; i < ni; i++) {
				long P = base + i;
				double r = b[P] + a2[P] * xs[i] + a3[P] * xn[i] +
				           a4[P] * xb[i] + a5[P] * xt[i];
				double w = a0[P];
				double den = ap[P] - w * Pm;
				double e = a1[P];
				if (i == ni - 1) {
					r += e * xl[ni];
					e = 0;
				}
				double inv = 1.0 / den;
				Pm = e * inv;
				Qm = (r + w * Qm) * inv;
				Pc[i] = Pm;
				Qc[i] = Qm;
			}
			double nx = Qc[ni - 1];
			xl[ni - 1] = nx;
			for (int i = ni - 2; i >= 0; i--) {
				nx = Qc[i] + Pc[i] * nx;
				xl[i] = nx;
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
	for (int a = 0; a < 3; a++)
		if (hi[a] <= lo[a])
			return FC_OK;
	for (int sw = 0; sw < sweeps; sw++) {
		for (int colour = 0; colour < 2; colour++) {
			sweep_x(f, x, lo, hi, colour);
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
