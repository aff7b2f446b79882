/* The SST k-omega equations: velocity gradients, blending functions,
 * production and its limiter, cross-diffusion, the first-cell values of
 * the automatic wall treatment, the k and omega solves, clipping, and
 * the eddy viscosity with its limiter. Called after every outer iteration
 * of the flow solver. */
#include "turb/turb_impl.h"

#include <string.h>

/* Zero-gradient ghosts of a cell field on physical sides, after a halo. */
static fc_status fill_zg(const fc_grid *g, double *v)
{
	const long st[3] = {1, g->sx, (long)g->sx * g->sy};
	const int ext[3] = {g->sx, g->sy, g->sz};
	for (int a = 0; a < 3; a++) {
		FC_TRY(fc_grid_halo_axis(g, FC_LOC_CELL, v, a));
		int ta = a == 0 ? 1 : 0, tb = a == 2 ? 1 : 2;
		for (int s = 0; s < 2; s++) {
			if (!g->phys[a][s])
				continue;
			int in0 = s == 0 ? 0 : g->n[a] - 1, sg = s == 0 ? -1 : 1;
			for (int q = -FC_NG; q < ext[tb] - FC_NG; q++)
				for (int r = -FC_NG; r < ext[ta] - FC_NG; r++) {
					int id[3];
					id[a] = in0;
					id[ta] = r;
					id[tb] = q;
					long I = (long)FC_IDX_RAW(g, id[0], id[1], id[2]);
					for (int m = 1; m <= FC_NG + s; m++)
						v[I + sg * m * st[a]] = v[I];
				}
		}
	}
	return FC_OK;
}

/* Derivative of cell field v along axis a at fluid cell P. At a wall face the
 * face value is `wall_zero` ? 0 (velocity: no slip) : v[P] (k, omega: no
 * flux); elsewhere the neighbour's centre value (ghosts included). */
static double dcell(const fc_turb *t, const double *v, long P, const int id[3],
                    int a, int wall_zero)
{
	const fc_grid *g = t->g;
	const long st[3] = {1, g->sx, (long)g->sx * g->sy};
	int i = id[a];
	double xl, vl, xr, vr;
	const unsigned wf = t->wface[P] >> (2 * a);
	if (wf & 1u) {
		xl = g->x[a][i];
		vl = wall_zero ? 0.0 : v[P];
	} else {
		xl = g->xc[a][i - 1];
		vl = v[P - st[a]];
	}
	if (wf & 2u) {
		xr = g->x[a][i + 1];
		vr = wall_zero ? 0.0 : v[P];
	} else {
		xr = g->xc[a][i + 1];
		vr = v[P + st[a]];
	}
	return (vr - vl) / (xr - xl);
}

static int solid_at(const fc_turb *t, long P)
{
	return t->f->solid && t->f->solid[P];
}

static double cell_vol(const fc_grid *g, const int id[3])
{
	return g->dx[0][id[0]] * g->dx[1][id[1]] * g->dx[2][id[2]];
}

/* Cut the coupling of the first cells across wall faces that are not box
 * sides (blocked faces, solid neighbours): no flux of k or omega. */
static void cut_inner_walls(const fc_turb *t, fc_flow_eq *eq)
{
	for (long q = 0; q < t->nwc; q++) {
		const fc_turb_wcell *w = &t->wc[q];
		if (w->box)
			continue;
		double *nb = eq->an[2 * w->a + w->s];
		eq->ap[w->P] -= nb[w->P];
		nb[w->P] = 0;
	}
}

static void fix_row(fc_flow_eq *eq, long P, double v)
{
	eq->ap[P] = 1;
	for (int q = 0; q < 6; q++)
		eq->an[q][P] = 0;
	eq->b[P] = v;
}

/* Diagonal dominance of a row: with upwind convection, a_nb >= 0, a
 * source b >= 0 and a_P >= sum a_nb, every Gauss-Seidel iterate from
 * non-negative values stays non-negative (an M-matrix). Round-off and an
 * unconverged continuity can take a_P below the sum; restore it. */
static void dominate(fc_flow_eq *eq, long P)
{
	double s = 0;
	for (int q = 0; q < 6; q++)
		s += eq->an[q][P];
	if (eq->ap[P] < s)
		eq->ap[P] = s;
}

/* The wall laws of a first cell P whose centre lies y from a wall, with
 * the speed U along it; returns the friction velocity. The cell's omega
 * is fixed to the largest over its walls of the viscous value or, under
 * the automatic treatment, its blend with the log-layer value; the
 * automatic treatment also sets the law's production (limited) and, with
 * the transition model, the log-layer omega. */
static double first_cell_laws(fc_turb *t, long P, double y, double U)
{
	const double rho = t->rho, nu = t->mu / rho;
	const double bs = FC_TURB_BETA_STAR;
	double ow = 6 * nu / (SST_B1 * y * y), ut;
	if (t->o.wall == FC_TURB_WALL_AUTO) {
		ut = fc_wall_utau(y, U, nu);
		double du = ut > 0 ? fc_wall_duplus_at(U / ut) : 1.0;
		double pw = rho * ut * ut * (1 - du) * ut * ut / nu * du;
		double ol = ut / (sqrt(bs) * FC_TURB_KAPPA * y);
		ow = sqrt(ow * ow + ol * ol);
		if (t->wlog)
			t->wlog[P] = fmax(t->wlog[P], ol);
		t->pk[P] = fmin(pw, t->o.c1 * bs * rho * t->k[P] * ow);
	} else {
		ut = sqrt(nu * U / y);
	}
	t->wom[P] = fmax(t->wom[P], ow);
	return ut;
}

/* ------------------------------------------------------------------ transition */

/* The onset function F_onset and F_turb of the gamma model at cell P. */
static void gamma_onset(const fc_turb *t, long P, double *fon, double *ftu)
{
	const double rho = t->rho, mu = t->mu;
	double kk = t->k[P], w = t->om[P], y = t->wd[P];
	/* a first cell of the wall treatment: its omega is fixed to the
	 * viscous/log-layer blend, whose viscous part would make any layer
	 * laminar there; the log-layer part sets R_T and Tu_L instead, so
	 * that a k near the law's equilibrium (a turbulent layer) keeps gamma
	 * and a k far below it (a laminar layer) loses it */
	if (t->wlog[P] > 0)
		w = t->wlog[P];
	double S = sqrt(fmax(t->s2[P], 0.0));
	double rt = rho * kk / (mu * w);
	double rev = rho * y * y * S / mu;
	double tul = fmin(100 * sqrt(2.0 / 3.0 * kk) / (w * y), 100.0);
	double lm = t->lam[P];
	double fpg = lm >= 0 ? fmin(1 + GAM_CPG1 * lm, GAM_CPG1_LIM) :
	                       fmin(1 + GAM_CPG2 * lm, GAM_CPG2_LIM);
	fpg = fmax(fpg, 0.0);
	double retc = GAM_CTU1 + GAM_CTU2 * exp(-GAM_CTU3 * tul * fpg);
	double f1 = fmin(rev / (2.2 * retc), 2.0);
	double f3 = fmax(1 - rt * rt * rt / (3.5 * 3.5 * 3.5), 0.0);
	*fon = fmax(f1 - f3, 0.0);
	double r2 = 0.5 * rt;
	*ftu = exp(-(r2 * r2) * (r2 * r2));
}

/* The extra production P_k^lim of the gamma model [kg m^-1 s^-3]. */
static double gamma_plim(const fc_turb *t, long P, double gm)
{
	const double rho = t->rho, mu = t->mu;
	double y = t->wd[P];
	double S = sqrt(fmax(t->s2[P], 0.0));
	double rev = rho * y * y * S / mu;
	double fl = fmin(fmax(rev / (2.2 * GAM_RETC_LIM) - 1, 0.0), 3.0);
	return 5 * GAM_CK * fmax(gm - 0.2, 0.0) * (1 - gm) * fl *
	       fmax(3 * GAM_CSEP * mu - t->mut[P], 0.0) * S * t->vort[P];
}

/* The intermittency equation: production F_length rho S F_onset
 * gamma (1 - gamma) and relaminarisation c_a2 rho Omega F_turb gamma
 * (c_e2 gamma - 1), each split into a non-negative source and a
 * non-negative diagonal, so that gamma stays >= 0; zero flux at walls. */
static fc_status hook_g(void *user, fc_flow *f, fc_flow_eq *eq)
{
	(void)f;
	fc_turb *t = user;
	const fc_grid *g = t->g;
	cut_inner_walls(t, eq);
	for (int k = 0; k < g->n[2]; k++)
		for (int j = 0; j < g->n[1]; j++)
			for (int i = 0; i < g->n[0]; i++) {
				int id[3] = {i, j, k};
				long P = (long)FC_IDX_RAW(g, i, j, k);
				if (solid_at(t, P)) {
					fix_row(eq, P, 1.0);
					continue;
				}
				double V = cell_vol(g, id), fon, ftu;
				gamma_onset(t, P, &fon, &ftu);
				double gm = t->gi[P];
				double S = sqrt(fmax(t->s2[P], 0.0));
				double p1 = GAM_FLEN * t->rho * S * fon * gm;
				double p2 = GAM_CA2 * t->rho * t->vort[P] * ftu * gm;
				eq->b[P] += (p1 + p2) * V;
				eq->ap[P] += (p1 + GAM_CE2 * p2) * V;
				dominate(eq, P);
			}
	return FC_OK;
}

static fc_status hook_k(void *user, fc_flow *f, fc_flow_eq *eq)
{
	(void)f;
	fc_turb *t = user;
	const fc_grid *g = t->g;
	cut_inner_walls(t, eq);
	fc_turb_inlet_fix(t, eq, 0, t->gk);
	for (int k = 0; k < g->n[2]; k++)
		for (int j = 0; j < g->n[1]; j++)
			for (int i = 0; i < g->n[0]; i++) {
				int id[3] = {i, j, k};
				long P = (long)FC_IDX_RAW(g, i, j, k);
				if (solid_at(t, P)) {
					fix_row(eq, P, t->kfloor);
					continue;
				}
				double V = cell_vol(g, id);
				/* destruction implicit, production explicit: a
				 * positive source and a positive diagonal keep k >= 0
				 * for the upwind part of the matrix */
				double dk = 1, pk = t->pk[P];
				if (t->gi) {
					/* the intermittency scales the production, and
					 * the destruction down to a tenth; the separation
					 * term P_lim builds k in laminar separation
					 * bubbles */
					double gm = t->gi[P];
					dk = fmax(gm, 0.1);
					pk = gm * pk + gamma_plim(t, P, gm);
				}
				eq->ap[P] += dk * FC_TURB_BETA_STAR * t->rho * t->om[P] * V;
				eq->b[P] += pk * V;
				dominate(eq, P);
			}
	return FC_OK;
}

static fc_status hook_w(void *user, fc_flow *f, fc_flow_eq *eq)
{
	(void)f;
	fc_turb *t = user;
	const fc_grid *g = t->g;
	const double g1 = SST_B1 / FC_TURB_BETA_STAR -
	                  SST_SW1 * FC_TURB_KAPPA * FC_TURB_KAPPA /
	                          sqrt(FC_TURB_BETA_STAR);
	const double g2 = SST_B2 / FC_TURB_BETA_STAR -
	                  SST_SW2 * FC_TURB_KAPPA * FC_TURB_KAPPA /
	                          sqrt(FC_TURB_BETA_STAR);
	cut_inner_walls(t, eq);
	fc_turb_inlet_fix(t, eq, 1, t->gw);
	for (int k = 0; k < g->n[2]; k++)
		for (int j = 0; j < g->n[1]; j++)
			for (int i = 0; i < g->n[0]; i++) {
				int id[3] = {i, j, k};
				long P = (long)FC_IDX_RAW(g, i, j, k);
				if (solid_at(t, P)) {
					fix_row(eq, P, t->omin);
					continue;
				}
				if (t->wom[P] > 0) {
					fix_row(eq, P, t->wom[P]);
					continue;
				}
				double V = cell_vol(g, id);
				double F1 = t->f1[P];
				double beta = F1 * SST_B1 + (1 - F1) * SST_B2;
				double gam = F1 * g1 + (1 - F1) * g2;
				/* gamma rho / mu_t times the limited production:
				 * gamma rho S^2 times the limiter's ratio */
				double pun = t->mut[P] * t->s2[P];
				double ratio = pun > 0 ? t->pk[P] / pun : 1.0;
				double w = t->om[P];
				eq->ap[P] += beta * t->rho * w * V;
				eq->b[P] += gam * t->rho * t->s2[P] * ratio * V;
				double cd = t->cd[P] * (1 - F1);
				if (cd > 0)
					eq->b[P] += cd * V;
				else
					eq->ap[P] -= cd / w * V;
				dominate(eq, P);
			}
	return FC_OK;
}

/* Clip k or omega to its floor (NaN included); returns the count. */
static long clip(const fc_turb *t, double *v, double floor_)
{
	const fc_grid *g = t->g;
	long n = 0;
	for (int k = 0; k < g->n[2]; k++)
		for (int j = 0; j < g->n[1]; j++)
			for (int i = 0; i < g->n[0]; i++) {
				long P = (long)FC_IDX_RAW(g, i, j, k);
				if (!(v[P] >= floor_)) {
					v[P] = floor_;
					n++;
				}
			}
	return fc_grid_sum_long(g, n);
}

/* tanh(x) for x >= 0, without the call where it is 1 to the last bit
 * (x >= 22, where the C library's tanh returns 1 too): the blending
 * functions near walls. */
static inline double tanh_sat(double x)
{
	return x >= 22 ? 1.0 : tanh(x);
}

/* The eddy viscosity limit: mu_t <= this times mu. */
#define FC_TURB_MUT_MAX 1e5

/* The boundary conditions of the k or omega equation: the inlet values
 * `v` per side where the side is an inlet, zero gradient elsewhere. */
static void kw_bc(fc_flow_scalar_opts *so, const double v[3][2])
{
	for (int a = 0; a < 3; a++)
		for (int s = 0; s < 2; s++) {
			so->bc[a][s] = FC_SBC_AUTO;
			so->bc_value[a][s] = v[a][s];
		}
}

/* The cell-centred velocity, one ghost layer from the ghost faces. */
static void cell_velocity(fc_turb *t)
{
	const fc_grid *g = t->g;
	const long st[3] = {1, g->sx, (long)g->sx * g->sy};
	for (int c = 0; c < 3; c++) {
		const double *u = t->f->u[c];
		for (int k = -1; k <= g->n[2]; k++)
			for (int j = -1; j <= g->n[1]; j++)
				for (int i = -1; i <= g->n[0]; i++) {
					long P = (long)FC_IDX_RAW(g, i, j, k);
					t->uc[c][P] = 0.5 * (u[P] + u[P + st[c]]);
				}
	}
}

/* The wall laws of every first cell, at the present cell velocity: the
 * friction velocity and wall shear of the cells next to box walls and the
 * friction velocity of the cells next to immersed bodies (which the heat
 * links read), with the first cells' omega and production as a side
 * effect (each update resets those before it uses them). */
static void wall_laws(fc_turb *t)
{
	const fc_grid *g = t->g;
	const double rho = t->rho, mu = t->mu;
	/* first cells: friction velocity, omega, and (automatic treatment)
	 * the production of the wall law */
	for (long q = 0; q < t->nwc; q++) {
		fc_turb_wcell *w = &t->wc[q];
		if (w->imm)
			continue;
		long P = w->P;
		double U2 = 0;
		for (int c = 0; c < 3; c++)
			if (c != w->a)
				U2 += t->uc[c][P] * t->uc[c][P];
		double U = sqrt(U2), y = w->y;
		double ut = first_cell_laws(t, P, y, U);
		w->utau = ut;
		w->tau = t->o.wall == FC_TURB_WALL_AUTO ?
		                 fc_turb_wall_blend(mu * U / y, rho * ut * ut,
		                                    fc_turb_gamma_at(t, P)) :
		                 rho * ut * ut;
	}

	/* cells next to immersed bodies: the same laws at the true wall
	 * distance, with the speed tangential to the body */
	for (int q = 0; q < t->niwc; q++) {
		const fc_ib_wall_cell *w = &t->iwc[q];
		long P = w->idx;
		const double n[3] = {w->n.x, w->n.y, w->n.z};
		double un = 0;
		for (int c = 0; c < 3; c++)
			un += t->uc[c][P] * n[c];
		double U2 = 0;
		for (int c = 0; c < 3; c++) {
			double ut = t->uc[c][P] - un * n[c];
			U2 += ut * ut;
		}
		double U = sqrt(U2);
		/* a centre on the surface (within round-off) would give an
		 * infinite viscous omega: bound y by a hundredth of the cell's
		 * smallest width */
		double hmin = fmin(g->dx[0][w->i], fmin(g->dx[1][w->j], g->dx[2][w->k]));
		double y = fmax(w->dist, 0.01 * hmin);
		t->utau_ib[P] = first_cell_laws(t, P, y, U);
	}
}

/* The state holds the cells alone; the next update's gradients and face
 * values read the ghosts, the walls' shear of the next iteration reads
 * uc, and a heat solve the friction velocities of the wall laws. All as
 * the last update of the run it resumes left them (to the last bit but
 * where that update clipped a cell next to a boundary: its ghost kept the
 * value before the clip; and, with the transition model, the blend of a
 * box wall's shear, which that update took from the intermittency before
 * its solve). */
fc_status fc_turb_state_read(fc_turb *t)
{
	fc_flow_scalar_opts so;
	fc_flow_scalar_opts_default(&so);
	kw_bc(&so, t->bck);
	FC_TRY(fc_flow_scalar_fill(t->f, &so, t->k));
	kw_bc(&so, t->bcw);
	FC_TRY(fc_flow_scalar_fill(t->f, &so, t->om));
	FC_TRY(fill_zg(t->g, t->mut));
	if (t->gi)
		FC_TRY(fill_zg(t->g, t->gi));
	cell_velocity(t);
	/* the wall laws the last update left: a run resumed with no
	 * iteration left to do (already converged, or at flow.max_iter)
	 * goes on to its heat solve with them */
	wall_laws(t);
	return FC_OK;
}

fc_status fc_turb_update(fc_turb *t)
{
	const fc_grid *g = t->g;
	fc_flow *f = t->f;
	const long st[3] = {1, g->sx, (long)g->sx * g->sy};
	const double rho = t->rho, mu = t->mu, nu = mu / rho;
	const double bs = FC_TURB_BETA_STAR;

	cell_velocity(t);

	/* strain rate, cross-diffusion, F1 */
	for (int k = 0; k < g->n[2]; k++)
		for (int j = 0; j < g->n[1]; j++)
			for (int i = 0; i < g->n[0]; i++) {
				int id[3] = {i, j, k};
				long P = (long)FC_IDX_RAW(g, i, j, k);
				if (solid_at(t, P)) {
					t->s2[P] = 0;
					t->cd[P] = 0;
					t->f1[P] = 0;
					continue;
				}
				double G[3][3];
				for (int c = 0; c < 3; c++)
					for (int a = 0; a < 3; a++)
						G[c][a] = a == c ?
						        (f->u[c][P + st[c]] - f->u[c][P]) / g->dx[c][id[c]] :
						        dcell(t, t->uc[c], P, id, a, 1);
				double s2 = 0;
				for (int c = 0; c < 3; c++)
					for (int a = 0; a < 3; a++)
						s2 += G[c][a] * (G[c][a] + G[a][c]);
				t->s2[P] = s2;
				double kk = t->k[P], w = t->om[P], y = t->wd[P];
				if (t->gi) {
					double w2 = 0, nd[3], nn = 0;
					for (int c = 0; c < 3; c++)
						for (int a = 0; a < 3; a++) {
							double d = G[c][a] - G[a][c];
							w2 += 0.5 * d * d;
						}
					t->vort[P] = sqrt(w2);
					/* the wall normal from the gradient of the
					 * distance, and the normal derivative of the
					 * normal velocity, n . grad (U . n) (n . grad n
					 * = 0 where |grad d| = 1) */
					for (int a = 0; a < 3; a++) {
						nd[a] = dcell(t, t->wd, P, id, a, 1);
						nn += nd[a] * nd[a];
					}
					double dv = 0;
					if (nn > 0) {
						for (int a = 0; a < 3; a++)
							nd[a] /= sqrt(nn);
						for (int c = 0; c < 3; c++)
							for (int a = 0; a < 3; a++)
								dv += nd[a] * nd[c] * G[c][a];
					}
					double lm = -7.57e-3 * dv * y * y / nu + 0.0128;
					t->lam[P] = fmin(fmax(lm, -1.0), 1.0);
				}
				double dkdw = 0;
				for (int a = 0; a < 3; a++)
					dkdw += dcell(t, t->k, P, id, a, 0) *
					        dcell(t, t->om, P, id, a, 0);
				double cd = 2 * rho * SST_SW2 / w * dkdw;
				t->cd[P] = cd;
				double cdp = fmax(cd, 1e-10);
				double a1 = fmax(sqrt(kk) / (bs * w * y), 500 * nu / (y * y * w));
				a1 = fmin(a1, 4 * rho * SST_SW2 * kk / (cdp * y * y));
				t->f1[P] = tanh_sat(a1 * a1 * a1 * a1);
				if (t->gi) {
					/* F3: F1 = 1 inside laminar layers */
					double ry = rho * y * sqrt(kk) / (120 * mu);
					double r4 = ry * ry * ry * ry;
					t->f1[P] = fmax(t->f1[P], exp(-r4 * r4));
				}
			}

	/* production with its limiter, from the eddy viscosity in use */
	for (int k = 0; k < g->n[2]; k++)
		for (int j = 0; j < g->n[1]; j++)
			for (int i = 0; i < g->n[0]; i++) {
				long P = (long)FC_IDX_RAW(g, i, j, k);
				double p = t->mut[P] * t->s2[P];
				t->pk[P] = fmin(p, t->o.c1 * bs * rho * t->k[P] * t->om[P]);
				t->wom[P] = 0;
				if (t->wlog)
					t->wlog[P] = 0;
			}

	wall_laws(t);

	/* diffusivities */
	for (int k = 0; k < g->n[2]; k++)
		for (int j = 0; j < g->n[1]; j++)
			for (int i = 0; i < g->n[0]; i++) {
				long P = (long)FC_IDX_RAW(g, i, j, k);
				double F1 = t->f1[P];
				double sk = F1 * SST_SK1 + (1 - F1) * SST_SK2;
				double sw = F1 * SST_SW1 + (1 - F1) * SST_SW2;
				t->gk[P] = mu + sk * t->mut[P];
				t->gw[P] = mu + sw * t->mut[P];
			}
	FC_TRY(fill_zg(g, t->gk));
	FC_TRY(fill_zg(g, t->gw));

	/* the two transport equations */
	fc_flow_scalar_opts so;
	fc_flow_scalar_opts_default(&so);
	so.sweeps = t->o.sweeps;
	so.scheme = t->o.scheme;
	so.pseudo_time = 1;
	so.user = t;
	kw_bc(&so, t->bck);
	so.gamma_field = t->gk;
	so.relax = t->o.relax_k;
	so.hook = hook_k;
	FC_TRY(fc_flow_scalar_solve(f, &so, t->k, &t->res[0]));
	t->nclip[0] = clip(t, t->k, t->kfloor);
	t->nclip_tot[0] += t->nclip[0];
	kw_bc(&so, t->bcw);
	so.gamma_field = t->gw;
	so.relax = t->o.relax_omega;
	so.hook = hook_w;
	FC_TRY(fc_flow_scalar_solve(f, &so, t->om, &t->res[1]));
	t->nclip[1] = clip(t, t->om, t->wfloor);
	t->nclip_tot[1] += t->nclip[1];
	if (t->gi) {
		for (size_t q = 0; q < g->ntot; q++)
			t->gg[q] = mu + t->mut[q] / GAM_SIGMA;
		FC_TRY(fill_zg(g, t->gg));
		for (int a = 0; a < 3; a++)
			for (int s = 0; s < 2; s++) {
				so.bc[a][s] = FC_SBC_AUTO;
				so.bc_value[a][s] = 1.0;
			}
		so.gamma_field = t->gg;
		so.relax = t->o.relax_k;
		so.hook = hook_g;
		FC_TRY(fc_flow_scalar_solve(f, &so, t->gi, &t->res_g));
		for (int k = 0; k < g->n[2]; k++)
			for (int j = 0; j < g->n[1]; j++)
				for (int i = 0; i < g->n[0]; i++) {
					long P = (long)FC_IDX_RAW(g, i, j, k);
					double v = t->gi[P];
					t->gi[P] = v >= 0 ? fmin(v, 1.0) : 0.0;
				}
		FC_TRY(fill_zg(g, t->gi));
		FC_CHECK(isfinite(t->res_g), FC_ERR_DIVERGED,
		         "turb: the intermittency residual is not a number at "
		         "iteration %d", fc_flow_iterations(f));
	}
	FC_CHECK(isfinite(t->res[0]) && isfinite(t->res[1]), FC_ERR_DIVERGED,
	         "turb: the k or omega residual is not a number at iteration %d",
	         fc_flow_iterations(f));

	/* the eddy viscosity with the SST limiter, F2 from the new k, omega */
	double *muf = fc_flow_get(f, FC_FLOW_MU);
	const double ra = t->o.relax_mut;
	for (int k = 0; k < g->n[2]; k++)
		for (int j = 0; j < g->n[1]; j++)
			for (int i = 0; i < g->n[0]; i++) {
				long P = (long)FC_IDX_RAW(g, i, j, k);
				double mt = 0;
				if (!solid_at(t, P)) {
					double kk = t->k[P], w = t->om[P], y = t->wd[P];
					double a2 = fmax(2 * sqrt(kk) / (bs * w * y),
					                 500 * nu / (y * y * w));
					double F2 = tanh_sat(a2 * a2);
					mt = rho * SST_A1 * kk /
					     fmax(SST_A1 * w, sqrt(t->s2[P]) * F2);
					if (!(mt >= 0))
						mt = 0;
					mt = fmin(mt, FC_TURB_MUT_MAX * mu);
				}
				t->mut[P] = ra * mt + (1 - ra) * t->mut[P];
				muf[P] = mu + t->mut[P];
			}
	FC_TRY(fill_zg(g, t->mut));
	FC_TRY(fc_flow_viscosity_changed(f));
	return FC_OK;
}
