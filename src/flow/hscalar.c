/* Scalar systems by hypre: GMRES on the 7-point (non-symmetric) system of
 * a cell scalar, preconditioned by one V-cycle of PFMG, across ranks.
 * Multigrid couples the whole box in every application, where the line
 * sweeps reach one cell across the lines per sweep: heat carried into
 * slow air by diffusion (behind a package's walls, between fruit) then
 * settles in a few iterations instead of hundreds. */
#include "flow/flow_impl.h"

#include <string.h>

#ifdef FC_HAVE_MPI
#include "flow/hstruct.h"

struct fc_ssolver {
	fc_hstruct h;
};

static fc_status ssolver_create(fc_flow *f, fc_ssolver **out)
{
	fc_ssolver *s;
	FC_CALLOC(s, 1);
	/* the centre, then the order of f->an: -x, +x, -y, +y, -z, +z */
	HYPRE_Int offs[7][3] = {{0, 0, 0},  {-1, 0, 0}, {1, 0, 0}, {0, -1, 0},
	                        {0, 1, 0},  {0, 0, -1}, {0, 0, 1}};
	fc_hstruct_create(f->g, 7, offs, 0, &s->h);
	*out = s;
	return FC_OK;
}

void fc_ssolver_destroy(fc_ssolver **sp)
{
	if (!sp || !*sp)
		return;
	fc_hstruct_destroy(&(*sp)->h);
	fc_free(*sp);
	*sp = NULL;
}

/* r = b - A x over the cells and |r| over all ranks (x's halo current) */
static fc_status residual(fc_flow *f, const double *x, double *r,
                          double *out)
{
	const fc_grid *g = f->g;
	const int lo[3] = {0, 0, 0}, hi[3] = {g->n[0], g->n[1], g->n[2]};
	fc_flow_matvec(f, x, r, lo, hi);
	const long n = (long)g->ntot;
#pragma omp parallel for schedule(static) if (n > f->omp_min)
	for (long q = 0; q < n; q++)
		r[q] = f->b[q] - r[q];
	double d;
	FC_TRY(fc_flow_dot(f, r, r, lo, hi, &d));
	*out = sqrt(d);
	return FC_OK;
}

fc_status fc_flow_hypre_gmres(fc_flow *f, double *x, int m, double rtol,
                              int *iters, double *rel)
{
	const fc_grid *g = f->g;
	*iters = 0;
	*rel = 0;
	FC_CHECK(m >= 1, FC_ERR_ARG, "flow: GMRES needs at least one iteration");
	if (!f->ss)
		FC_TRY(ssolver_create(f, &f->ss));
	FC_TRY(fc_grid_halo(g, FC_LOC_CELL, x));
	const long n = (long)g->ntot;
	double *buf = fc_calloc((size_t)n, sizeof *buf);
	FC_CHECK(buf, FC_ERR_NOMEM, "flow: out of memory");
	double r0;
	fc_status st = residual(f, x, buf, &r0);
	if (st != FC_OK || !(r0 > 0) || !isfinite(r0)) {
		fc_free(buf);
		return st;
	}
	/* the correction: (A + shift) dx = b - A x, so that the shift below
	 * slows the outer iterations by 1e-10 at most and moves nothing
	 * they converge to */
	fc_hstruct *h = &f->ss->h;
	fc_hstruct_set_vector(h, h->bv, buf);
	HYPRE_StructVectorSetConstantValues(h->xv, 0.0);
	HYPRE_StructVectorAssemble(h->xv);
	/* hypre wants matrix entries: the neighbours' coefficients negated
	 * (in a scratch array, the system stays as it is); the diagonal
	 * raised by 1e-10 of itself, as for the pressure (PFMG's weights
	 * are 0/0 on exactly dominant rows without couplings along an
	 * axis) */
	for (HYPRE_Int e = 0; e < 7; e++) {
		const double *src = e == 0 ? f->ap : f->an[e - 1];
		double sg = e == 0 ? 1 + 1e-10 : -1;
#pragma omp parallel for schedule(static) if (n > f->omp_min)
		for (long q = 0; q < n; q++)
			buf[q] = sg * src[q];
		fc_hstruct_set_entry(h, e, buf);
	}
	HYPRE_StructMatrixAssemble(h->A);
	MPI_Comm comm = h->comm;
	HYPRE_StructSolver solver, precond;
	HYPRE_StructGMRESCreate(comm, &solver);
	HYPRE_StructGMRESSetKDim(solver, m);
	HYPRE_StructGMRESSetMaxIter(solver, m);
	/* relative to the first residual, as the line-sweep GMRES: hypre's
	 * relative test is against |b| */
	HYPRE_StructGMRESSetTol(solver, 0.0);
	HYPRE_StructGMRESSetAbsoluteTol(solver, rtol * r0);
	HYPRE_StructPFMGCreate(comm, &precond);
	HYPRE_StructPFMGSetMaxIter(precond, 1);
	HYPRE_StructPFMGSetTol(precond, 0.0);
	HYPRE_StructPFMGSetZeroGuess(precond);
	fc_hstruct_pfmg_options(precond, 2); /* red-black Gauss-Seidel */
	HYPRE_StructGMRESSetPrecond(solver, HYPRE_StructPFMGSolve,
	                            HYPRE_StructPFMGSetup, precond);
	HYPRE_ClearAllErrors();
	HYPRE_StructGMRESSetup(solver, h->A, h->bv, h->xv);
	HYPRE_StructGMRESSolve(solver, h->A, h->bv, h->xv);
	HYPRE_Int it = 0;
	HYPRE_StructGMRESGetNumIterations(solver, &it);
	HYPRE_ClearAllErrors(); /* "not converged" is the caller's to judge */
	HYPRE_StructGMRESDestroy(solver);
	HYPRE_StructPFMGDestroy(precond);
	memset(buf, 0, (size_t)n * sizeof *buf);
	fc_hstruct_get_vector(h, h->xv, buf);
	/* a correction that is not finite on some rank (a breakdown of
	 * PFMG) is not applied: *iters = -1 tells the caller */
	const int lo[3] = {0, 0, 0}, hi[3] = {g->n[0], g->n[1], g->n[2]};
	double d2;
	st = fc_flow_dot(f, buf, buf, lo, hi, &d2);
	if (st != FC_OK || !isfinite(d2)) {
		fc_free(buf);
		*iters = -1;
		return st;
	}
#pragma omp parallel for schedule(static) if (n > f->omp_min)
	for (long q = 0; q < n; q++)
		x[q] += buf[q];
	double r1 = 0;
	st = fc_grid_halo(g, FC_LOC_CELL, x);
	if (st == FC_OK)
		st = residual(f, x, buf, &r1);
	fc_free(buf);
	FC_TRY(st);
	*iters = (int)it;
	*rel = r1 / r0;
	return FC_OK;
}

#else

void fc_ssolver_destroy(fc_ssolver **sp)
{
	(void)sp;
}

fc_status fc_flow_hypre_gmres(fc_flow *f, double *x, int m, double rtol,
                              int *iters, double *rel)
{
	(void)f;
	(void)x;
	(void)m;
	(void)rtol;
	*iters = 0;
	*rel = 0;
	return FC_FAIL(FC_ERR_ARG, "this fruitcool was built without hypre "
	                           "(FC_WITH_MPI=OFF): use heat.precond = lines");
}

#endif
