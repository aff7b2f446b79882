/* The pressure-correction equation: assembly, solution (hypre Struct
 * PCG/PFMG across ranks, or the built-in multigrid PCG), correction. */
#include "flow/flow_impl.h"

#include <string.h>

#ifdef FC_HAVE_MPI
#include "flow/hstruct.h"
#endif

struct fc_psolver {
	fc_flow_psolver kind;
	fc_mg *mg;
#ifdef FC_HAVE_MPI
	fc_hstruct h;
	HYPRE_StructSolver solver, precond;
	int have_solver;
	int warned_breakdown;
#endif
};

fc_flow_psolver fc_psolver_kind(fc_flow_psolver k)
{
	if (k != FC_PSOLVER_AUTO)
		return k;
#ifdef FC_HAVE_MPI
	return FC_PSOLVER_HYPRE_PCG;
#else
	return FC_PSOLVER_MG;
#endif
}

double fc_psolver_bytes_per_cell(fc_flow_psolver kind)
{
	/* hypre: matrix (4 symmetric entries), two vectors, the PCG work
	 * vectors (4) and a PFMG hierarchy of about as much again; mg:
	 * levels of 7 arrays summing to ~1.15x the finest, plus 5 CG
	 * vectors */
	kind = fc_psolver_kind(kind);
	return kind == FC_PSOLVER_MG ? 8.0 * (7 * 1.15 + 5) : 8.0 * 22;
}

fc_status fc_psolver_create(fc_flow *f, fc_psolver **out)
{
	*out = NULL;
	fc_psolver *ps;
	FC_CALLOC(ps, 1);
	ps->kind = fc_psolver_kind(f->o.psolver);
	const fc_grid *g = f->g;
	if (ps->kind == FC_PSOLVER_MG) {
		if (g->nranks > 1) {
			fc_free(ps);
			return FC_FAIL(FC_ERR_ARG,
			               "flow.pressure_solver = mg runs on one rank "
			               "only; use hypre-pcg with %d ranks",
			               g->nranks);
		}
		fc_status st = fc_mg_create(g, &ps->mg);
		if (st != FC_OK) {
			fc_free(ps);
			FC_TRY(st);
		}
		*out = ps;
		return FC_OK;
	}
#ifdef FC_HAVE_MPI
	/* symmetric: the centre and the three low neighbours */
	HYPRE_Int offs[4][3] = {{0, 0, 0}, {-1, 0, 0}, {0, -1, 0}, {0, 0, -1}};
	fc_hstruct_create(g, 4, offs, 1, &ps->h);
	*out = ps;
	return FC_OK;
#else
	fc_free(ps);
	return FC_FAIL(FC_ERR_ARG, "this fruitcool was built without hypre "
	                           "(FC_WITH_MPI=OFF): use pressure_solver = mg");
#endif
}

#ifdef FC_HAVE_MPI
static void hypre_free_solver(fc_psolver *ps)
{
	if (!ps->have_solver)
		return;
	if (ps->kind == FC_PSOLVER_HYPRE_PCG) {
		HYPRE_StructPCGDestroy(ps->solver);
		HYPRE_StructPFMGDestroy(ps->precond);
	} else {
		HYPRE_StructPFMGDestroy(ps->solver);
	}
	ps->have_solver = 0;
}
#endif

void fc_psolver_destroy(fc_psolver **pp)
{
	if (!pp || !*pp)
		return;
	fc_psolver *ps = *pp;
	fc_mg_destroy(&ps->mg);
#ifdef FC_HAVE_MPI
	if (ps->kind != FC_PSOLVER_MG) {
		hypre_free_solver(ps);
		fc_hstruct_destroy(&ps->h);
	}
#endif
	fc_free(ps);
	*pp = NULL;
}

#ifdef FC_HAVE_MPI
static fc_status hypre_solve(fc_flow *f, fc_psolver *ps, double *x,
                             int rebuild, int *iters, double *rel)
{
	const fc_grid *g = f->g;
	MPI_Comm comm = ps->h.comm;
	/* hypre wants matrix entries: negate the neighbour coefficients.
	 * And the diagonal raised by 1e-10 of itself: on a packed box at
	 * 2.2 mm cells PFMG's V-cycle returned NaN on this (symmetric,
	 * diagonally dominant, finite) matrix, so PCG stopped before its first
	 * iteration in every solve of the run; with the shift it solves as
	 * usual. The likely cause: rows whose couplings along one axis are
	 * all zero and which are exactly dominant (no outlet) make PFMG's
	 * interpolation weights along that axis 0/0. The shift changes p' by
	 * ~1e-10 of itself. */
	double *w = f->an[0], *s = f->an[2], *bt = f->an[4], *ap = f->ap;
	long n = (long)g->ntot;
#pragma omp parallel for schedule(static) if (n > f->omp_min)
	for (long q = 0; q < n; q++) {
		w[q] = -w[q];
		s[q] = -s[q];
		bt[q] = -bt[q];
		ap[q] *= 1 + 1e-10;
	}
	double *vals[4] = {f->ap, w, s, bt};
	for (HYPRE_Int e = 0; e < 4; e++)
		fc_hstruct_set_entry(&ps->h, e, vals[e]);
	HYPRE_StructMatrixAssemble(ps->h.A);
	fc_hstruct_set_vector(&ps->h, ps->h.bv, f->b);
	fc_grid_fill(g, x, 0.0);
	fc_hstruct_set_vector(&ps->h, ps->h.xv, x);
	if (rebuild || !ps->have_solver) {
		hypre_free_solver(ps);
		if (ps->kind == FC_PSOLVER_HYPRE_PCG) {
			HYPRE_StructPCGCreate(comm, &ps->solver);
			HYPRE_StructPCGSetTwoNorm(ps->solver, 1);
			HYPRE_StructPFMGCreate(comm, &ps->precond);
			HYPRE_StructPFMGSetMaxIter(ps->precond, 1);
			HYPRE_StructPFMGSetTol(ps->precond, 0.0);
			HYPRE_StructPFMGSetZeroGuess(ps->precond);
			/* weighted Jacobi: with hypre's red-black Gauss-Seidel
			 * the V-cycle is not a positive-definite preconditioner
			 * of this matrix on stretched grids and PCG breaks down
			 * at its first iteration (zero or negative alpha): the
			 * correction is then silently zero */
			fc_hstruct_pfmg_options(ps->precond, 1);
			HYPRE_StructPCGSetPrecond(ps->solver, HYPRE_StructPFMGSolve,
			                          HYPRE_StructPFMGSetup, ps->precond);
			HYPRE_StructPCGSetTol(ps->solver, f->o.p_rtol);
			HYPRE_StructPCGSetMaxIter(ps->solver, f->o.p_maxit);
			HYPRE_StructPCGSetup(ps->solver, ps->h.A, ps->h.bv, ps->h.xv);
		} else {
			HYPRE_StructPFMGCreate(comm, &ps->solver);
			fc_hstruct_pfmg_options(ps->solver, 1); /* weighted Jacobi: red-black GS
						       * diverges here as a solver */
			HYPRE_StructPFMGSetTol(ps->solver, f->o.p_rtol);
			HYPRE_StructPFMGSetMaxIter(ps->solver, f->o.p_maxit);
			HYPRE_StructPFMGSetLogging(ps->solver, 1);
			HYPRE_StructPFMGSetup(ps->solver, ps->h.A, ps->h.bv, ps->h.xv);
		}
		ps->have_solver = 1;
	}
	HYPRE_Int it = 0;
	HYPRE_Real r = 0;
	HYPRE_ClearAllErrors();
	HYPRE_Int err = 0;
	if (ps->kind == FC_PSOLVER_HYPRE_PCG) {
		err = HYPRE_StructPCGSolve(ps->solver, ps->h.A, ps->h.bv, ps->h.xv);
		HYPRE_StructPCGGetNumIterations(ps->solver, &it);
		HYPRE_StructPCGGetFinalRelativeResidualNorm(ps->solver, &r);
	} else {
		HYPRE_StructPFMGSolve(ps->solver, ps->h.A, ps->h.bv, ps->h.xv);
		HYPRE_StructPFMGGetNumIterations(ps->solver, &it);
		HYPRE_StructPFMGGetFinalRelativeResidualNorm(ps->solver, &r);
	}
	HYPRE_ClearAllErrors(); /* "not converged" is reported by the caller */
	if (err && it <= 1 && !(r > 0)) {
		/* a breakdown before the first update: nothing was solved.
		 * Report no reduction rather than hypre's zero residual. */
		r = 1;
		if (!ps->warned_breakdown && g->rank == 0)
			fc_log(FC_LOG_WARN, "flow: the pressure solver (hypre PCG) "
			       "broke down at its first iteration; this "
			       "correction is zero (try flow.pressure_solver = "
			       "mg or hypre-pfmg)");
		ps->warned_breakdown = 1;
	}
	fc_hstruct_get_vector(&ps->h, ps->h.xv, x);
	*iters = (int)it;
	*rel = (double)r;
	return FC_OK;
}
#endif

fc_status fc_psolver_solve(fc_flow *f, fc_psolver *ps, double *x, int rebuild,
                           int *iters, double *rel)
{
	if (ps->kind == FC_PSOLVER_MG) {
		if (rebuild)
			FC_TRY(fc_mg_setup(ps->mg, f->ap, f->an));
		else
			FC_TRY(fc_mg_update(ps->mg, f->ap, f->an));
		return fc_mg_solve(ps->mg, f->b, x, f->o.p_rtol, f->o.p_maxit,
		                   iters, rel);
	}
#ifdef FC_HAVE_MPI
	return hypre_solve(f, ps, x, rebuild, iters, rel);
#else
	(void)x;
	(void)rebuild;
	(void)iters;
	(void)rel;
	return FC_FAIL(FC_ERR_INTERNAL, "no hypre in this build");
#endif
}

/* ------------------------------------------------------------------ assembly */

fc_status fc_flow_assemble_pressure(fc_flow *f, double *res)
{
	const fc_grid *g = f->g;
	const long s1 = g->sx, s2 = (long)g->sx * g->sy;
	const int nj = g->n[1], nk = g->n[2], ni = g->n[0];
	const long nlines = (long)nj * nk;
	FC_TRY(fc_flow_partial(f, (size_t)nlines, 3));
	double *part = f->partial;
	const double rho = f->o.rho;
	const double *u = f->us[0], *v = f->us[1], *w = f->us[2];
	const double *D0 = f->D[0], *D1 = f->D[1], *D2 = f->D[2];
	const double *dx = g->dx[0], *dy = g->dx[1], *dz = g->dx[2];
	double *ap = f->ap, *b = f->b;
	double *a0 = f->an[0], *a1 = f->an[1], *a2 = f->an[2], *a3 = f->an[3],
	       *a4 = f->an[4], *a5 = f->an[5];
#pragma omp parallel for schedule(static) if (nlines * ni > f->omp_min)
	for (long L = 0; L < nlines; L++) {
		int j = (int)(L % nj), k = (int)(L / nj);
		double sm = 0, sf = 0, sb = 0;
		const double Ax = dy[j] * dz[k];
		for (int i = 0; i < ni; i++) {
			long P = (long)FC_IDX_RAW(g, i, j, k);
			double Ay = dx[i] * dz[k], Az = dx[i] * dy[j];
			double fw = rho * Ax * u[P], fe = rho * Ax * u[P + 1];
			double fs = rho * Ay * v[P], fn = rho * Ay * v[P + s1];
			double fb = rho * Az * w[P], ft = rho * Az * w[P + s2];
			double m = (fe - fw) + (fn - fs) + (ft - fb);
			double cw = rho * Ax * D0[P], ce = rho * Ax * D0[P + 1];
			double cs = rho * Ay * D1[P], cn = rho * Ay * D1[P + s1];
			double cb = rho * Az * D2[P], ct = rho * Az * D2[P + s2];
			a0[P] = cw;
			a1[P] = ce;
			a2[P] = cs;
			a3[P] = cn;
			a4[P] = cb;
			a5[P] = ct;
			ap[P] = (cw + ce) + (cs + cn) + (cb + ct);
			b[P] = -m;
			sm += fabs(m);
			sb += m;
			sf += 0.5 * (fabs(fw) + fabs(fe) + fabs(fs) + fabs(fn) +
			             fabs(fb) + fabs(ft));
		}
		part[3 * L] = sm;
		part[3 * L + 1] = sf;
		part[3 * L + 2] = sb;
	}
	double m[3];
	fc_flow_partial_sum(f, (size_t)nlines, 3, m);
	*res = m[1] > 0 ? m[0] / m[1] : (m[0] > 0 ? 1.0 : 0.0);
	if (!isfinite(m[0]))
		*res = NAN;
	/* outlets: p' = 0 on the boundary face, ghost p' = -p'_P */
	for (int a = 0; a < 3; a++)
		for (int s = 0; s < 2; s++) {
			if (!g->phys[a][s] || f->o.bc[a][s].type != FC_BC_OUTLET)
				continue;
			double *nb = f->an[2 * a + s];
			int lo[3] = {0, 0, 0}, hi[3] = {g->n[0], g->n[1], g->n[2]};
			if (s == 0)
				hi[a] = 1;
			else
				lo[a] = g->n[a] - 1;
			for (int k = lo[2]; k < hi[2]; k++)
				for (int j = lo[1]; j < hi[1]; j++)
					for (int i = lo[0]; i < hi[0]; i++) {
						long P = (long)FC_IDX_RAW(g, i, j, k);
						ap[P] += nb[P];
						nb[P] = 0;
					}
		}
	/* solid cells: p' = 0 (their faces are blocked, so nothing couples) */
	long nsolid = 0;
	if (f->solid) {
		for (int k = 0; k < nk; k++)
			for (int j = 0; j < nj; j++)
				for (int i = 0; i < ni; i++) {
					long P = (long)FC_IDX_RAW(g, i, j, k);
					if (!f->solid[P])
						continue;
					nsolid++;
					ap[P] = 1;
					b[P] = 0;
					for (int q = 0; q < 6; q++)
						f->an[q][P] = 0;
				}
	}
	/* a fluid cell whose six faces are all blocked (between boards, or
	 * boxed in by blocked faces) has no equation: p' = 0, as in a solid
	 * cell, so that the multigrid and Krylov solvers see no zero row */
#pragma omp parallel for schedule(static) if (nlines * ni > f->omp_min)
	for (long L = 0; L < nlines; L++) {
		int j = (int)(L % nj), k = (int)(L / nj);
		for (int i = 0; i < ni; i++) {
			long P = (long)FC_IDX_RAW(g, i, j, k);
			if (!(ap[P] > 0)) {
				ap[P] = 1;
				b[P] = 0;
				for (int q = 0; q < 6; q++)
					f->an[q][P] = 0;
			}
		}
	}
	if (!f->has_outlet) {
		/* A closed domain: make the system compatible (remove the mean
		 * imbalance, round-off or inexact inlet profiles) and pin the
		 * level at global cell (0,0,0) by doubling its diagonal, which
		 * leaves the solution of a compatible system unchanged. */
		double nfl = fc_grid_global_cells(g) -
		             (double)fc_grid_sum_long(g, nsolid);
		double mean = nfl > 0 ? m[2] / nfl : 0.0;
#pragma omp parallel for schedule(static) if (nlines * ni > f->omp_min)
		for (long L = 0; L < nlines; L++) {
			int j = (int)(L % nj), k = (int)(L / nj);
			for (int i = 0; i < ni; i++) {
				long P = (long)FC_IDX_RAW(g, i, j, k);
				if (!f->solid || !f->solid[P])
					b[P] += mean;
			}
		}
		if (g->off[0] == 0 && g->off[1] == 0 && g->off[2] == 0) {
			long P = (long)FC_IDX_RAW(g, 0, 0, 0);
			ap[P] *= 2;
		}
	}
	for (int k = 0; k < f->nhooks; k++) {
		if (!f->hooks[k].pressure)
			continue;
		fc_flow_eq eq;
		memset(&eq, 0, sizeof eq);
		eq.var = FC_FLOW_P;
		eq.loc = FC_LOC_CELL;
		for (int a = 0; a < 3; a++) {
			eq.lo[a] = 0;
			eq.hi[a] = g->n[a];
		}
		eq.ap = ap;
		for (int q = 0; q < 6; q++)
			eq.an[q] = f->an[q];
		eq.b = b;
		eq.x = f->pc;
		FC_TRY(f->hooks[k].pressure(f->hooks[k].user, f, &eq));
	}
	return FC_OK;
}

/* ------------------------------------------------------------------ correction */

/* u = u* + D grad p' on every owned face (p' ghosts filled first). */
static fc_status correct_velocity(fc_flow *f)
{
	const fc_grid *g = f->g;
	const long st[3] = {1, g->sx, (long)g->sx * g->sy};
	FC_TRY(fc_flow_fill_cell(f, f->pc, 1, 0.0));
	for (int c = 0; c < 3; c++) {
		int lo[3], hi[3];
		fc_grid_owned(g, (fc_grid_loc)c, lo, hi);
		const int nj = hi[1] - lo[1], nk = hi[2] - lo[2];
		const long nlines = (long)nj * nk;
		const double *us = f->us[c], *D = f->D[c], *pc = f->pc;
		double *u = f->u[c];
		const long sc = st[c];
#pragma omp parallel for schedule(static) if (nlines * (hi[0] - lo[0]) > f->omp_min)
		for (long L = 0; L < nlines; L++) {
			int j = lo[1] + (int)(L % nj), k = lo[2] + (int)(L / nj);
			for (int i = lo[0]; i < hi[0]; i++) {
				long P = (long)FC_IDX_RAW(g, i, j, k);
				u[P] = us[P] + D[P] * (pc[P - sc] - pc[P]);
			}
		}
		FC_TRY(fc_flow_fill_velocity(f, c, u));
	}
	return FC_OK;
}

fc_status fc_flow_correct(fc_flow *f)
{
	const fc_grid *g = f->g;
	FC_TRY(correct_velocity(f));
	const double ap_ = f->o.relax_p;
	double *p = f->p;
	const double *pc = f->pc;
	const int nj = g->n[1], nk = g->n[2], ni = g->n[0];
	const long nlines = (long)nj * nk;
	FC_TRY(fc_flow_partial(f, (size_t)nlines, 2));
	double *part = f->partial;
#pragma omp parallel for schedule(static) if (nlines * ni > f->omp_min)
	for (long L = 0; L < nlines; L++) {
		int j = (int)(L % nj), k = (int)(L / nj);
		double s = 0, vol = 0;
		for (int i = 0; i < ni; i++) {
			long P = (long)FC_IDX_RAW(g, i, j, k);
			p[P] += ap_ * pc[P];
			double V = g->dx[0][i] * g->dx[1][j] * g->dx[2][k];
			s += p[P] * V;
			vol += V;
		}
		part[2 * L] = s;
		part[2 * L + 1] = vol;
	}
	if (!f->has_outlet) {
		/* keep the volume mean of p at zero in a closed domain */
		double m[2];
		fc_flow_partial_sum(f, (size_t)nlines, 2, m);
		double mean = m[0] / m[1];
#pragma omp parallel for schedule(static) if (nlines * ni > f->omp_min)
		for (long L = 0; L < nlines; L++) {
			int j = (int)(L % nj), k = (int)(L / nj);
			for (int i = 0; i < ni; i++)
				p[FC_IDX_RAW(g, i, j, k)] -= mean;
		}
	}
	FC_TRY(fc_flow_fill_cell(f, f->p, 1, 1.0));
	return FC_OK;
}

/* ------------------------------------------------------------------ projection */

fc_status fc_flow_project(fc_flow *f, double rtol, double *before,
                          double *after)
{
	const fc_grid *g = f->g;
	FC_CHECK(rtol > 0 && rtol < 1, FC_ERR_ARG,
	         "flow: projection tolerance %g must lie in (0, 1)", rtol);
	/* the pressure-correction system on the current velocity (us = u:
	 * the system's right-hand side is the divergence of the corrected
	 * field), with the momentum's D of the last iteration as weights */
	double r0 = 0, r1 = 0;
	/* a state read from file has no D: uniform weights on the open
	 * faces (the flow is not advanced) */
	if (!f->have_D)
		FC_TRY(fc_flow_uniform_D(f));
	for (int c = 0; c < 3; c++)
		memcpy(f->us[c], f->u[c], g->ntot * sizeof(double));
	FC_TRY(fc_flow_assemble_pressure(f, &r0));
	if (!(r0 > 1e-8)) {
		/* divergence-free already (a mass error below 1e-8 of the
		 * throughput, as a projection leaves it on a large grid), or
		 * no flow: nothing to gain, and a relative tolerance on
		 * round-off would only spin the solver */
		if (before)
			*before = r0;
		if (after)
			*after = r0;
		return FC_OK;
	}
	double save_tol = f->o.p_rtol;
	int save_it = f->o.p_maxit;
	f->o.p_rtol = rtol;
	f->o.p_maxit = 10 * save_it > 2000 ? 10 * save_it : 2000;
	int its = 0;
	double rel = 0;
	fc_status s = fc_psolver_solve(f, f->ps, f->pc, 1, &its, &rel);
	/* hypre keeps the tolerance of its set-up: the iteration's own
	 * solver is set up again at its next call */
	f->o.p_rtol = save_tol;
	f->o.p_maxit = save_it;
#ifdef FC_HAVE_MPI
	if (f->ps->kind != FC_PSOLVER_MG)
		hypre_free_solver(f->ps);
#endif
	FC_TRY(s);
	/* the velocity alone is corrected: p keeps the iteration's value */
	FC_TRY(correct_velocity(f));
	for (int c = 0; c < 3; c++)
		memcpy(f->us[c], f->u[c], g->ntot * sizeof(double));
	FC_TRY(fc_flow_assemble_pressure(f, &r1));
	fc_log(FC_LOG_DEBUG, "flow: projection: continuity %.3e -> %.3e (%d "
	       "iterations, relative residual %.2e)", r0, r1, its, rel);
	if (before)
		*before = r0;
	if (after)
		*after = r1;
	return FC_OK;
}

