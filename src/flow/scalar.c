/* Steady transport of cell scalars by the current velocity: the same
 * finite volumes, convection scheme and line smoother as momentum. */
#include "flow/flow_impl.h"

#include <string.h>

void fc_flow_scalar_opts_default(fc_flow_scalar_opts *o)
{
	memset(o, 0, sizeof *o);
	o->relax = 1.0;
	o->sweeps = 4;
	o->scheme = FC_SCHEME_LIMITED_LINEAR;
}

/* Ghosts of a scalar from its boundary conditions. */
fc_status fc_flow_scalar_fill(fc_flow *f, const fc_flow_scalar_opts *o,
                              double *phi)
{
	const fc_grid *g = f->g;
	const long st[3] = {1, g->sx, (long)g->sx * g->sy};
	int ext[3] = {g->sx, g->sy, g->sz};
	for (int a = 0; a < 3; a++) {
		FC_TRY(fc_grid_halo_axis(g, FC_LOC_CELL, phi, a));
		int ta = a == 0 ? 1 : 0, tb = a == 2 ? 1 : 2;
		for (int s = 0; s < 2; s++) {
			if (!g->phys[a][s])
				continue;
			fc_scalar_bc_type t = o->bc[a][s];
			if (t == FC_SBC_AUTO)
				t = f->o.bc[a][s].type == FC_BC_INLET ?
				            FC_SBC_VALUE : FC_SBC_ZERO_GRADIENT;
			double v = o->bc_value[a][s];
			int sg = s == 0 ? -1 : 1, in0 = s == 0 ? 0 : g->n[a] - 1;
			for (int q = -FC_NG; q < ext[tb] - FC_NG; q++)
				for (int r = -FC_NG; r < ext[ta] - FC_NG; r++) {
					int id[3];
					id[a] = in0;
					id[ta] = r;
					id[tb] = q;
					long I = (long)FC_IDX_RAW(g, id[0], id[1], id[2]);
					for (int m = 1; m <= FC_NG; m++) {
						double vin = phi[I - sg * (m - 1) * st[a]];
						phi[I + sg * m * st[a]] =
						        t == FC_SBC_VALUE ? 2 * v - vin : vin;
					}
					if (s == 1)
						phi[I + (FC_NG + 1) * st[a]] =
						        phi[I + FC_NG * st[a]];
				}
		}
	}
	return FC_OK;
}

fc_status fc_flow_scalar_solve(fc_flow *f, const fc_flow_scalar_opts *o,
                               double *phi, double *residual)
{
	const fc_grid *g = f->g;
	FC_CHECK(o && phi, FC_ERR_ARG, "flow: scalar: no options or field");
	FC_CHECK(o->gamma_field || (isfinite(o->gamma) && o->gamma >= 0),
	         FC_ERR_ARG, "flow: scalar: diffusivity %g must be >= 0",
	         o->gamma);
	FC_CHECK(o->relax > 0 && o->relax <= 1 && o->sweeps >= 1, FC_ERR_ARG,
	         "flow: scalar: relax in (0, 1] and sweeps >= 1");
	int lo[3] = {0, 0, 0}, hi[3] = {g->n[0], g->n[1], g->n[2]};
	FC_TRY(fc_flow_scalar_fill(f, o, phi));
	fc_flow_assemble_transport(f, &f->geo[3], phi, o->gamma_field,
	                           o->gamma, o->scheme, lo, hi, NULL);
	fc_flow_fold_scalar(f, o, phi, lo, hi);
	if (o->bounded) {
		/* boundedness on a flow whose fluxes do not balance yet: a cell
		 * with a net mass inflow would have a_P below the sum of its
		 * neighbours' coefficients, and the steady scalar no bounded
		 * solution (the mass that vanishes there keeps bringing heat).
		 * Its continuity sink is dropped: the equation becomes
		 * div(rho u phi) - phi div(rho u) = ... there, which keeps the
		 * maximum principle and changes nothing where the flow
		 * conserves mass. (Before the hook: an immersed link's wall
		 * term then adds to a dominant row.) */
		double *ap = f->ap;
		double *const *an = f->an;
		for (int k = 0; k < g->n[2]; k++)
			for (int j = 0; j < g->n[1]; j++)
				for (int i = 0; i < g->n[0]; i++) {
					long P = (long)FC_IDX_RAW(g, i, j, k);
					double snb = an[0][P] + an[1][P] + an[2][P] + an[3][P] +
					             an[4][P] + an[5][P];
					if (ap[P] < snb)
						ap[P] = snb;
				}
	}
	if (o->source) {
		for (int k = 0; k < g->n[2]; k++)
			for (int j = 0; j < g->n[1]; j++)
				for (int i = 0; i < g->n[0]; i++) {
					long P = (long)FC_IDX_RAW(g, i, j, k);
					f->b[P] += o->source[P] * g->dx[0][i] *
					           g->dx[1][j] * g->dx[2][k];
				}
	}
	if (o->hook) {
		fc_flow_eq eq;
		memset(&eq, 0, sizeof eq);
		eq.var = FC_FLOW_SCALAR;
		eq.loc = FC_LOC_CELL;
		memcpy(eq.lo, lo, sizeof lo);
		memcpy(eq.hi, hi, sizeof hi);
		eq.ap = f->ap;
		for (int q = 0; q < 6; q++)
			eq.an[q] = f->an[q];
		eq.b = f->b;
		eq.x = phi;
		FC_TRY(o->hook(o->user, f, &eq));
	}
	/* the scalar's scale: its boundary values and its largest magnitude */
	double scale = 0;
	for (int a = 0; a < 3; a++)
		for (int s = 0; s < 2; s++)
			scale = fmax(scale, fabs(o->bc_value[a][s]));
	for (int k = 0; k < g->n[2]; k++)
		for (int j = 0; j < g->n[1]; j++)
			for (int i = 0; i < g->n[0]; i++)
				scale = fmax(scale, fabs(phi[FC_IDX_RAW(g, i, j, k)]));
	fc_grid_max(g, &scale, 1);
	double res = 0;
	FC_TRY(fc_flow_relax(f, -1, phi, o->relax, o->pseudo_time, scale, lo,
	                     hi, NULL, &res));
	if (o->krylov_maxit > 0) {
		int its;
		double rel;
		int pc = o->precond;
		if (pc == FC_SPRECOND_AUTO)
			pc = fc_grid_have_mpi() ? FC_SPRECOND_PFMG : FC_SPRECOND_LINES;
		its = -1;
		if (pc == FC_SPRECOND_PFMG)
			FC_TRY(fc_flow_hypre_gmres(f, phi, o->krylov_maxit,
			                           o->krylov_rtol, &its, &rel));
		if (pc == FC_SPRECOND_PFMG && its < 0) {
			/* this outer iteration under the line sweeps instead */
			if (!f->ss_failed && g->rank == 0)
				fc_log(FC_LOG_WARN, "flow: scalar: hypre's PFMG gave "
				       "a correction that is not finite; such outer "
				       "iterations fall back to the line sweeps");
			f->ss_failed = 1;
		}
		if (its < 0)
			FC_TRY(fc_flow_gmres(f, FC_LOC_CELL, phi, lo, hi, o->sweeps,
			                     o->krylov_maxit, o->krylov_rtol, &its,
			                     &rel));
		if (o->krylov_its)
			*o->krylov_its += its;
		fc_log(FC_LOG_DEBUG, "flow: scalar: GMRES %d iterations, "
		       "residual %.2e of its first", its, rel);
	} else {
		FC_TRY(fc_flow_line_sweeps(f, FC_LOC_CELL, phi, lo, hi,
		                           o->sweeps));
	}
	FC_TRY(fc_flow_scalar_fill(f, o, phi));
	if (residual)
		*residual = res;
	return FC_OK;
}
