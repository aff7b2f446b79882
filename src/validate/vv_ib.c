/* Verification and validation of the immersed boundaries and of heat
 * transfer: a sphere in uniform flow (drag against Schiller-Naumann and
 * the accepted 1.09 at Re 100, Nusselt against Whitaker), independence of
 * the sphere's position relative to the grid, heat and vapour balances on
 * a packed box, and the heat-mass analogy at equal diffusivities. */
#include "validate/validate_impl.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fruitcool/heat.h"
#include "fruitcool/ib.h"
#include "fruitcool/turb.h"

/* Nodes of one axis: uniform cells of width h over [c - a, c + a] and
 * geometric growth by q outwards to [lo, hi]. */
static fc_status axis_nodes(double lo, double hi, double c, double a,
                            double h, double q, double **out, int *n)
{
	int cap = 4096, m = 0;
	double *left = fc_malloc((size_t)cap, sizeof *left);
	double *x = fc_malloc((size_t)cap, sizeof *x);
	FC_CHECK(left && x, FC_ERR_NOMEM, "vv: out of memory");
	/* uniform part, with its ends clipped to the box */
	double u0 = fmax(c - a, lo), u1 = fmin(c + a, hi);
	int nu = (int)ceil((u1 - u0) / h - 1e-9);
	double hu = (u1 - u0) / nu;
	/* left growth */
	double xl = u0, w = hu;
	int nl = 0;
	while (xl > lo + 1e-12 && nl < cap - 1) {
		w *= q;
		xl -= w;
		if (xl < lo + 0.5 * w)
			xl = lo;
		left[nl++] = xl;
	}
	for (int i = nl - 1; i >= 0; i--)
		x[m++] = left[i];
	for (int i = 0; i <= nu; i++)
		x[m++] = u0 + hu * i;
	double xr = u1;
	w = hu;
	while (xr < hi - 1e-12 && m < cap - 1) {
		w *= q;
		xr += w;
		if (xr > hi - 0.5 * w)
			xr = hi;
		x[m++] = xr;
	}
	fc_free(left);
	*out = x;
	*n = m - 1;
	return FC_OK;
}

/* Diagnostic: FC_VV_SPHERE_PROFILE=PREFIX writes PREFIX.DhN.tsv: the
 * local Nusselt number q D / (k dT) against the angle from the front
 * stagnation point (flow along +x), area-weighted in 5-degree bands over
 * the triangles inside the domain (y, z >= 0 for the quarter domain), with
 * each band's share of the heat flow; then the cut links by theta; by
 * angle, the cut cells' k, intermittency, speed along the surface and
 * pressure coefficient, and (with a turbulence model) the eddy viscosity
 * ratio of the air within a tenth of a diameter. */
/* The 5-degree band of the angle from the front stagnation point of a
 * point at d from the centre (flow along +x); the angle in radians. */
static int angle_band(fc_vec3 d, int nb, double *theta)
{
	double c = -d.x / fc_v3_norm(d);
	double th = acos(fmax(-1.0, fmin(1.0, c)));
	int b = (int)(th * 180 / FC_PI / 5);
	if (theta)
		*theta = th;
	return b >= nb ? nb - 1 : b;
}

static fc_status write_nu_profile(const fc_ib *ib, const fc_grid *g,
                                  fc_flow *f, const fc_heat_result *hr,
                                  fc_vec3 cen, double D, double k,
                                  const fc_vv_sphere *sc, const fc_turb *tb)
{
	const char *path = getenv("FC_VV_SPHERE_PROFILE");
	if (!path || !*path)
		return FC_OK;
	enum { NB = 36 };
	double qa[NB] = {0}, ar[NB] = {0}, qtot = 0;
	const fc_mesh *m = fc_ib_body_mesh(ib, 0);
	for (int t = 0; t < m->nt; t++) {
		const int *v = m->t + 3 * t;
		fc_vec3 x = fc_v3_scale(fc_v3_add(fc_v3_add(m->v[v[0]], m->v[v[1]]),
		                                  m->v[v[2]]), 1.0 / 3);
		fc_vec3 d = fc_v3_sub(x, cen);
		if (sc->quarter && (d.y < 0 || d.z < 0))
			continue;
		int b = angle_band(d, NB, NULL);
		int gt = hr->tri_start[0] + t;
		qa[b] += hr->tri_q[gt] * hr->tri_area[gt];
		ar[b] += hr->tri_area[gt];
		qtot += hr->tri_q[gt] * hr->tri_area[gt];
	}
	char name[4096];
	snprintf(name, sizeof name, "%s.Dh%g.tsv", path, sc->dh);
	fc_file pf;
	FC_TRY(fc_file_open(&pf, name, 0));
	fprintf(pf.fp, "# Re %g D/h %g Nu %.5g\ntheta_deg\tNu_local\tshare\n",
	        sc->re, sc->dh, sc->nu);
	for (int b = 0; b < NB; b++)
		fprintf(pf.fp, "%.1f\t%.6g\t%.6g\n", 5.0 * b + 2.5,
		        ar[b] > 0 ? qa[b] / ar[b] * D / k : 0,
		        fabs(qtot) > 0 ? qa[b] / qtot : 0);
	/* the cut links by their wall fraction theta: share of the links, share
	 * of the laminar link flux k A (T_w - T_P) / (theta L), mean T_w - T_P */
	double cnt[10] = {0}, fl[10] = {0}, dt[10] = {0}, nall = 0, fall = 0;
	int nl;
	const fc_ib_link *l = fc_ib_scalar_links(ib, &nl);
	for (int q = 0; q < nl; q++) {
		double L, A;
		fc_ib_scalar_link_geom(g, &l[q], &L, &A);
		double d = 1.0 - hr->T[l[q].P];
		double fq = k * A * d / (l[q].theta * L);
		int b = (int)(l[q].theta * 10);
		b = b > 9 ? 9 : b;
		cnt[b] += 1;
		fl[b] += fq;
		dt[b] += d;
		nall += 1;
		fall += fq;
	}
	fprintf(pf.fp, "# theta_bin\tlink_share\tflux_share\tmean_dT\n");
	for (int b = 0; b < 10; b++)
		fprintf(pf.fp, "# %.2f\t%.4f\t%.4f\t%.4f\n", 0.1 * b + 0.05,
		        nall > 0 ? cnt[b] / nall : 0, fall > 0 ? fl[b] / fall : 0,
		        cnt[b] > 0 ? dt[b] / cnt[b] : 0);
	/* the cells next to the sphere by angle: their mean k / U^2 (0
	 * laminar), intermittency, speed along the surface towards the rear
	 * (negative: the layer has separated) and pressure coefficient
	 * against the outlet's (rho = U = 1) */
	const double *kf = tb ? fc_turb_field(tb, FC_TURB_K) : NULL;
	const double *gf = tb ? fc_turb_field(tb, FC_TURB_GAMMA) : NULL;
	const double *uf[3] = {fc_flow_get(f, FC_FLOW_U), fc_flow_get(f, FC_FLOW_V),
	                       fc_flow_get(f, FC_FLOW_W)};
	const long st[3] = {1, g->sx, (long)g->sx * g->sy};
	const double *pc = fc_flow_get(f, FC_FLOW_P);
	double wk[NB] = {0}, wg[NB] = {0}, wu[NB] = {0}, wp[NB] = {0}, wn[NB] = {0};
	int nw;
	const fc_ib_wall_cell *wc = fc_ib_wall_cells(ib, &nw);
	for (int q = 0; q < nw; q++) {
		fc_vec3 x = {g->xc[0][wc[q].i], g->xc[1][wc[q].j], g->xc[2][wc[q].k]};
		fc_vec3 d = fc_v3_sub(x, cen);
		double th, rp = hypot(d.y, d.z);
		int b = angle_band(d, NB, &th);
		long P = wc[q].idx;
		double uc[3];
		for (int a = 0; a < 3; a++)
			uc[a] = 0.5 * (uf[a][P] + uf[a][P + st[a]]);
		/* e_theta = (sin th, cos th n_perp), n_perp the unit vector
		 * from the axis */
		double ut = uc[0] * sin(th);
		if (rp > 0)
			ut += cos(th) * (uc[1] * d.y + uc[2] * d.z) / rp;
		wk[b] += kf ? kf[P] : 0.0;
		wg[b] += gf ? gf[P] : (tb ? 1.0 : 0.0);
		wu[b] += ut;
		wp[b] += 2 * pc[P];
		wn[b] += 1;
	}
	fprintf(pf.fp, "# theta_deg\tk_wall_cells\tgamma_wall_cells\t"
	               "u_theta_wall_cells\tCp_wall_cells\n");
	for (int b = 0; b < NB; b++) {
		double w = wn[b] > 0 ? 1.0 / wn[b] : 0;
		fprintf(pf.fp, "# %.1f\t%.4g\t%.4f\t%.4f\t%.4f\n", 5.0 * b + 2.5,
		        wk[b] * w, wg[b] * w, wu[b] * w, wp[b] * w);
	}
	/* the air within a tenth of a diameter of the surface by angle: its
	 * mean and largest eddy viscosity ratio mu_t / mu */
	const double *mt = tb ? fc_turb_mut(tb) : NULL;
	if (mt) {
		double sm[NB] = {0}, mx[NB] = {0}, sn[NB] = {0};
		const double mu = D / sc->re; /* rho = U = 1 */
		for (int kk = 0; kk < g->n[2]; kk++)
			for (int j = 0; j < g->n[1]; j++)
				for (int i = 0; i < g->n[0]; i++) {
					fc_vec3 x = {g->xc[0][i], g->xc[1][j], g->xc[2][kk]};
					fc_vec3 d = fc_v3_sub(x, cen);
					double r = fc_v3_norm(d);
					if (r <= 0.5 * D || r > 0.6 * D)
						continue;
					int b = angle_band(d, NB, NULL);
					double v = mt[FC_IDX_RAW(g, i, j, kk)] / mu;
					sm[b] += v;
					mx[b] = fmax(mx[b], v);
					sn[b] += 1;
				}
		fprintf(pf.fp, "# theta_deg\tmut_mu_mean_0.1D\tmut_mu_max_0.1D\n");
		for (int b = 0; b < NB; b++)
			fprintf(pf.fp, "# %.1f\t%.4g\t%.4g\n", 5.0 * b + 2.5,
			        sn[b] > 0 ? sm[b] / sn[b] : 0, mx[b]);
	}
	return fc_file_commit(&pf);
}

fc_status fc_vv_sphere_run(fc_vv_sphere *sc)
{
	const double D = 1, U = 1, rho = 1;
	double h = D / sc->dh;
	double c[3] = {sc->off[0] * h, sc->off[1] * h, sc->off[2] * h};
	double *nodes[3] = {NULL, NULL, NULL};
	int n[3];
	fc_status s = FC_OK;
	fc_grid *g = NULL;
	fc_flow *f = NULL;
	fc_ib *ib = NULL;
	fc_heat_result *hr = NULL;
	fc_turb *tb = NULL;
	double a = 0.65 * D;
	/* the grid is that of the unshifted sphere: the shift `off` moves the
	 * sphere relative to the cells (the uniform part stays centred on the
	 * origin, half a shift less of margin on one side) */
	FC_TRY_GOTO(s, axis_nodes(-sc->up, sc->down, 0, a, h, sc->growth,
	                          &nodes[0], &n[0]), done);
	for (int q = 1; q < 3; q++)
		FC_TRY_GOTO(s, axis_nodes(sc->quarter ? 0 : -sc->side, sc->side, 0,
		                          a, h, sc->growth, &nodes[q], &n[q]), done);
	fc_grid_opts go;
	fc_grid_opts_default(&go);
	for (int q = 0; q < 3; q++) {
		go.n[q] = n[q];
		go.nodes[q] = nodes[q];
		go.lo[q] = nodes[q][0];
		go.len[q] = nodes[q][n[q]] - nodes[q][0];
		go.stretch[q] = 1;
	}
	go.nranks = 1;
	FC_TRY_GOTO(s, fc_grid_create(&go, &g), done);
	if (!g->active)
		goto done;
	sc->cells = (long)fc_grid_cells(g);
	fc_flow_opts fo;
	fc_flow_opts_default(&fo);
	fo.rho = rho;
	fo.mu = rho * U * D / sc->re;
	fo.bc[0][0].type = FC_BC_INLET;
	fo.bc[0][0].vel[0] = U;
	fo.bc[0][1].type = FC_BC_OUTLET;
	fo.init[0] = U;
	fo.max_iter = (int)fc_vv_env_double("FC_VV_MAXIT", 3000);
	fo.tol = 1e-6;
	fo.monitor_tol = 1e-6;
	fo.monitor_window = 30;
	fo.relax_u = 0.8;
	FC_TRY_GOTO(s, fc_flow_create(g, &fo, &f), done);
	fc_vec3 cen = fc_v3(c[0], sc->quarter ? 0 : c[1], sc->quarter ? 0 : c[2]);
	double rad = 0.5 * D;
	fc_ib_opts io;
	fc_ib_opts_default(&io);
	io.sharp = sc->sharp;
	io.theta_min = fc_vv_env_double("FC_VV_THETA_MIN", io.theta_min);
	io.scalar_centroid = (int)fc_vv_env_double("FC_VV_SCALAR_CENTROID",
	                                     io.scalar_centroid);
	io.allow_outside = sc->quarter;
	io.wall_floor = fc_vv_env_double("FC_VV_WALL_FLOOR", io.wall_floor);
	FC_TRY_GOTO(s, fc_ib_create_spheres(g, NULL, 1, &cen, &rad, &io, &ib),
	            done);
	FC_TRY_GOTO(s, fc_ib_attach(ib, f), done);
	if (sc->turb) {
		fc_turb_opts to;
		fc_vv_turb_defaults(&to);
		if (sc->transition)
			to.transition = FC_TURB_TRANS_GAMMA;
		to.intensity = sc->ti;
		to.length = sc->tl * D;
		FC_TRY_GOTO(s, fc_turb_create(f, &to, fc_ib_wall_distance(ib), &tb),
		            done);
		if (sc->wall_ib)
			FC_TRY_GOTO(s, fc_turb_attach_ib(tb, ib), done);
	}
	fc_flow_stats st;
	double t0 = fc_time_now();
	FC_TRY_GOTO(s, fc_flow_solve(f, &st), done);
	sc->iters = st.iterations;
	fc_log(FC_LOG_INFO, "sphere: %s, residuals %.2e %.2e %.2e %.2e",
	       st.converged ? "converged" : "NOT converged", st.res[0],
	       st.res[1], st.res[2], st.res[3]);
	/* drag by the momentum balance of the box: inflow minus outflow of
	 * momentum and pressure force (the sides are symmetry planes: no
	 * flux of x momentum, no shear) */
	double mom[2] = {0, 0};
	{
		const double *u = fc_flow_get(f, FC_FLOW_U);
		const double *p = fc_flow_get(f, FC_FLOW_P);
		for (int side = 0; side < 2; side++) {
			int fi = side ? g->n[0] : 0, ci = side ? g->n[0] - 1 : 0;
			for (int k = 0; k < g->n[2]; k++)
				for (int j = 0; j < g->n[1]; j++) {
					double A = g->dx[1][j] * g->dx[2][k];
					double uf = u[FC_IDX_RAW(g, fi, j, k)];
					long P = (long)FC_IDX_RAW(g, ci, j, k);
					long G = side ? P + 1 : P - 1;
					double pf = 0.5 * (p[P] + p[G]);
					mom[side] += (rho * uf * uf + pf) * A;
				}
		}
	}
	double F = mom[0] - mom[1];
	double qarea = sc->quarter ? 0.25 : 1.0;
	double aref = qarea * FC_PI * 0.25 * D * D;
	sc->cd = F / (0.5 * rho * U * U * aref);
	double fb[3];
	FC_TRY_GOTO(s, fc_ib_body_forces(ib, f, fb), done);
	sc->cd_surf = fb[0] / (0.5 * rho * U * U * aref);
	fc_heat_opts ho;
	/* diagnostic knobs: FC_VV_HEAT_LAMINAR=1 heats through laminar cut
	 * links on a flow with the wall treatment, FC_VV_HEAT_PRT sets the
	 * turbulent Prandtl number (1e8: no eddy diffusivity) */
	const int heat_law = tb && sc->wall_ib &&
	                     fc_vv_env_double("FC_VV_HEAT_LAMINAR", 0) < 0.5;
	fc_vv_heat_opts(&ho, fo.mu / sc->pr, heat_law ? tb : NULL,
	                io.wall_floor);
	ho.prt = fc_vv_env_double("FC_VV_HEAT_PRT", ho.prt);
	if (tb && sc->wall_ib) {
		/* mean y+ of the first cells (true wall distance) */
		int nw;
		const fc_ib_wall_cell *wc = fc_ib_wall_cells(ib, &nw);
		double yp = 0;
		for (int q = 0; q < nw; q++)
			yp += wc[q].dist * fc_turb_ib_utau(tb, wc[q].idx) / (fo.mu / rho);
		sc->yplus = nw > 0 ? yp / nw : 0;
	}
	FC_TRY_GOTO(s, fc_heat_solve(f, ib, &ho, &hr), done);
	sc->nu = hr->heat.fruit / (qarea * FC_PI * D * D * 1.0) * D / ho.k;
	FC_TRY_GOTO(s, write_nu_profile(ib, g, f, hr, cen, D, ho.k, sc, tb), done);
	sc->imb = hr->heat.imbalance;
	sc->wall_s = fc_time_now() - t0;
	if (sc->after)
		FC_TRY_GOTO(s, sc->after(sc->user, sc, f, ib, &ho, hr), done);
	fc_log(FC_LOG_INFO,
	       "sphere Re %g D/h %g off %g %g %g: %ld cells, %d it, Cd %.4f "
	       "(surface %.4f), Nu %.4f, heat imbalance %.2e, %.1f s",
	       sc->re, sc->dh, sc->off[0], sc->off[1], sc->off[2], sc->cells,
	       sc->iters, sc->cd, sc->cd_surf, sc->nu, sc->imb, sc->wall_s);
	if (tb)
		fc_log(FC_LOG_INFO, "sphere (SST, I %g, wall treatment %s): mean "
		       "first-cell y+ %.2f", sc->ti, sc->wall_ib ? "on" : "off",
		       sc->yplus);
done:
	fc_heat_result_destroy(&hr);
	fc_turb_destroy(&tb);
	fc_ib_destroy(&ib);
	fc_flow_destroy(&f);
	fc_grid_destroy(&g);
	for (int q = 0; q < 3; q++)
		fc_free(nodes[q]);
	return s;
}

static double cd_schiller(double re)
{
	return 24 / re * (1 + 0.15 * pow(re, 0.687));
}

/* The standard drag curve of Clift, Grace & Weber (1978, table 5.2) for
 * 20 < Re <= 260; printed beside the required reference. */
static double cd_clift(double re)
{
	return 24 / re * (1 + 0.1935 * pow(re, 0.6305));
}

static double nu_whitaker(double re, double pr)
{
	return 2 + (0.4 * sqrt(re) + 0.06 * pow(re, 2.0 / 3)) * pow(pr, 0.4);
}

void fc_vv_sphere_defaults(fc_vv_sphere *c, double re, double dh)
{
	memset(c, 0, sizeof *c);
	c->re = re;
	c->pr = 0.7362;
	c->dh = dh;
	c->quarter = 1;
	c->up = fc_vv_env_double("FC_VV_UP", 5);
	c->down = fc_vv_env_double("FC_VV_DOWN", 10);
	c->side = fc_vv_env_double("FC_VV_SIDE", 5);
	c->growth = fc_vv_env_double("FC_VV_GROWTH", 1.12);
	c->sharp = 1;
}


/* One Reynolds number: drag and Nusselt number against the references.
 * `wide`: a domain twice as large (the far field of a slow flow). */
static fc_status sphere_check(fc_vv_report *r, double re, double cd_ref,
                              const char *cd_what, int wide)
{
	fc_vv_sphere c;
	/* D/h 24 at Re 100 and below; above, the cells scale with the
	 * boundary layer's thickness ~ D / sqrt(Re) */
	double dh = 24 * sqrt(fmax(1.0, re / 100));
	fc_vv_sphere_defaults(&c, re, fc_vv_env_double("FC_VV_SPHERE_DH", dh));
	if (wide) {
		c.up = fc_vv_env_double("FC_VV_UP", 10);
		c.down = fc_vv_env_double("FC_VV_DOWN", 20);
		c.side = fc_vv_env_double("FC_VV_SIDE", 10);
	}
	FC_TRY(fc_vv_sphere_run(&c));
	fc_log(FC_LOG_INFO, "sphere Re %g: Cd %.4f against the standard drag "
	       "curve of Clift, Grace & Weber (1978) %.4f (%+.1f %%)", re, c.cd,
	       cd_clift(re), 100 * (c.cd / cd_clift(re) - 1));
	char q[96];
	snprintf(q, sizeof q, "Cd_vs_%s", cd_what);
	fc_vv_check(r, q, c.cd, cd_ref, 0.03, FC_VV_REL);
	fc_vv_check(r, "Nu_vs_Whitaker", c.nu, nu_whitaker(re, c.pr), 0.05,
	            FC_VV_REL);
	fc_vv_check(r, "heat_imbalance", fabs(c.imb), 1e-3, 0, FC_VV_MAX);
	return FC_OK;
}

fc_status fc_vv_ib_sphere_re20(fc_vv_report *r, const fc_vv_opts *o)
{
	(void)o;
	return sphere_check(r, 20, cd_schiller(20), "SchillerNaumann", 1);
}

fc_status fc_vv_ib_sphere_re100(fc_vv_report *r, const fc_vv_opts *o)
{
	(void)o;
	return sphere_check(r, 100, 1.09, "accepted_1.09", 0);
}

fc_status fc_vv_ib_sphere_re200(fc_vv_report *r, const fc_vv_opts *o)
{
	(void)o;
	return sphere_check(r, 200, cd_schiller(200), "SchillerNaumann", 0);
}

/* ------------------------------------------------------------------ packed box */

/* A small vented box with four spheres (a fifth is optional), touching each other, the
 * floor and the upstream wall, on a uniform grid of cell `h`. */
typedef struct box_case {
	double h;
	int lewis;        /* equal diffusivities: rho D = k / cp */
	fc_heat_result *hr;
	double t_s;
	long cells;
	const char *outdir;
	unsigned char *fluid; /* copy of the fluid cells (lewis) */
	size_t ncell_arr;
} box_case;

static fc_status box_package(fc_package **out)
{
	fc_package *p;
	FC_TRY(fc_package_create_preset("open-box", &p));
	fc_status s = FC_OK;
	FC_TRY_GOTO(s, fc_package_set_box(p, 0.16, 0.12, 0.10, fc_vv_env_double("FC_VV_BOX_BOARD", 0.004)), fail);
	fc_package_clear_holes(p, -1);
	const char *holes[] = {"x- circle 60 30 36 36", "x- slot 60 75 80 20",
	                       "x+ circle 60 30 36 36", "x+ slot 60 75 80 20"};
	int nh = (int)fc_vv_env_double("FC_VV_BOX_NHOLES", 4);
	for (int i = 0; i < nh; i++) {
		int w;
		fc_hole hl;
		FC_TRY_GOTO(s, fc_hole_parse(holes[i], &w, &hl), fail);
		FC_TRY_GOTO(s, fc_package_add_hole(p, w, &hl), fail);
	}
	FC_TRY_GOTO(s, fc_package_check(p), fail);
	*out = p;
	return FC_OK;
fail:
	fc_package_destroy(&p);
	return s;
}

static int cell_owned_vv(const fc_grid *g, int i, int j, int k)
{
	return i >= 0 && i < g->n[0] && j >= 0 && j < g->n[1] && k >= 0 &&
	       k < g->n[2];
}

static fc_status box_run(box_case *bc)
{
	fc_status s = FC_OK;
	fc_package *pkg = NULL;
	fc_grid *g = NULL;
	fc_flow *f = NULL;
	fc_ib *ib = NULL;
	FC_TRY(box_package(&pkg));
	const double r = 0.02;
	const fc_vec3 c[5] = {{0.024, 0.030, 0.024}, {0.064, 0.030, 0.024},
	                      {0.064, 0.070, 0.024}, {0.115, 0.060, 0.045},
	                      {0.044, 0.055, 0.0575}};
	double rad[5] = {r, r, r, r, r};
	fc_vec3 cc[5];
	memcpy(cc, c, sizeof cc);
	double lift = fc_vv_env_double("FC_VV_BOX_LIFT", 0);
	for (int q = 0; q < 5; q++) {
		cc[q].z += lift;
		cc[q].x += lift;
	}
	fc_grid_opts go;
	fc_grid_opts_default(&go);
	double lo = -0.06, hi = 0.24;
	go.lo[0] = lo;
	go.len[0] = hi - lo;
	double mg = fc_vv_env_double("FC_VV_BOX_MARGIN", 0);
	go.lo[1] = -mg;
	go.lo[2] = -mg;
	go.len[1] = 0.12 + 2 * mg;
	go.len[2] = 0.10 + 2 * mg;
	for (int a = 0; a < 3; a++)
		go.n[a] = (int)lround(go.len[a] / bc->h);
	go.nranks = 1;
	FC_TRY_GOTO(s, fc_grid_create(&go, &g), done);
	if (!g->active)
		goto done;
	bc->cells = (long)fc_grid_cells(g);
	fc_flow_opts fo;
	fc_flow_opts_default(&fo);
	fo.bc[0][0].vel[0] = fc_vv_env_double("FC_VV_BOX_U", 0.005);
	fo.init[0] = 0;
	fo.max_iter = 2000;
	fo.tol = 1e-6;
	fo.monitor_tol = 1e-6;
	/* SIMPLE with pressure relaxation: SIMPLEC diverges on this vented
	 * box (jets through one-cell-thick boards), see docs/ib.md */
	fo.simplec = (int)fc_vv_env_double("FC_VV_BOX_SIMPLEC", 0);
	fo.relax_u = 0.7;
	fo.relax_p = fo.simplec ? 1.0 : 0.3;
	if (fc_vv_env_double("FC_VV_BOX_MG", 0) > 0)
		fo.psolver = FC_PSOLVER_MG;
	fo.max_iter = (int)fc_vv_env_double("FC_VV_MAXIT", 1500);
	FC_TRY_GOTO(s, fc_flow_create(g, &fo, &f), done);
	fc_ib_opts io;
	fc_ib_opts_default(&io);
	io.sharp = (int)fc_vv_env_double("FC_VV_SHARP", 1);
	io.scalar_centroid = (int)fc_vv_env_double("FC_VV_SCALAR_CENTROID",
	                                     io.scalar_centroid);
	int nsph = (int)fc_vv_env_double("FC_VV_BOX_NSPH", 4);
	FC_TRY_GOTO(s, fc_ib_create_spheres(g, fc_vv_env_double("FC_VV_BOX_NOPKG", 0) > 0 ? NULL : pkg,
	                                    nsph, cc, rad, &io, &ib), done);
	fc_ib_counts cn;
	fc_ib_get_counts(ib, &cn);
	fc_log(FC_LOG_INFO, "box: fluid %ld body %ld board %ld pocket %ld "
	       "blocked faces %ld cut links %ld", cn.fluid, cn.solid_body,
	       cn.solid_board, cn.pocket, cn.blocked_faces, cn.cut_links);
	FC_TRY_GOTO(s, fc_ib_attach(ib, f), done);
	double t0 = fc_time_now();
	fc_flow_stats st;
	FC_TRY_GOTO(s, fc_flow_solve(f, &st), done);
	fc_log(FC_LOG_INFO, "box: flow %s in %d iterations",
	       st.converged ? "converged" : "NOT converged", st.iterations);
	fc_heat_opts ho;
	fc_heat_opts_default(&ho);
	ho.tol = 1e-10;
	ho.max_iter = 4000;
	if (bc->lewis)
		ho.dv = ho.k / ho.cp / fo.rho;
	FC_TRY_GOTO(s, fc_heat_solve(f, ib, &ho, &bc->hr), done);
	bc->t_s = fc_time_now() - t0;
	if (bc->outdir) {
		char path[2048];
		snprintf(path, sizeof path, "%s/balance-fruit.vtp", bc->outdir);
		FC_TRY_GOTO(s, fc_heat_write_vtp(bc->hr, path), done);
		snprintf(path, sizeof path, "%s/balance-fruit.csv", bc->outdir);
		FC_TRY_GOTO(s, fc_heat_write_table(bc->hr, path), done);
		snprintf(path, sizeof path, "%s/balance-hist.tsv", bc->outdir);
		FC_TRY_GOTO(s, fc_heat_write_histogram(bc->hr, path), done);
	}
	if (bc->lewis) {
		const unsigned char *cls = fc_ib_cell_class(ib);
		bc->ncell_arr = g->ntot;
		bc->fluid = fc_malloc(g->ntot, 1);
		FC_CHECK_GOTO(s, bc->fluid, FC_ERR_NOMEM, done, "vv: out of memory");
		for (size_t q = 0; q < g->ntot; q++)
			bc->fluid[q] = cls[q] == 0;
		/* owned cells only */
		for (int k = -FC_NG; k < g->sz - FC_NG; k++)
			for (int j = -FC_NG; j < g->sy - FC_NG; j++)
				for (int i = -FC_NG; i < g->sx - FC_NG; i++)
					if (!cell_owned_vv(g, i, j, k))
						bc->fluid[FC_IDX_RAW(g, i, j, k)] = 0;
	}
	/* the result borrows the meshes of ib: keep copies of what the
	 * checks need, drop the mesh pointers */
	for (int b = 0; b < bc->hr->nbody; b++)
		bc->hr->mesh[b] = NULL;
	fc_log(FC_LOG_INFO, "box: %ld cells, heat %.6g W fruit / %.6g W air, "
	       "vapour %.6g / %.6g kg/s, mean h %.3f W/m2K, %.1f s, %d it res %.2e", bc->cells,
	       bc->hr->heat.fruit, bc->hr->heat.air, bc->hr->vapour.fruit,
	       bc->hr->vapour.air, bc->hr->h_mean, bc->t_s, bc->hr->iterations, bc->hr->res_t);
done:
	fc_ib_destroy(&ib);
	fc_flow_destroy(&f);
	fc_grid_destroy(&g);
	fc_package_destroy(&pkg);
	return s;
}

fc_status fc_vv_ib_balance(fc_vv_report *r, const fc_vv_opts *o)
{
	(void)o;
	box_case bc;
	memset(&bc, 0, sizeof bc);
	bc.h = fc_vv_env_double("FC_VV_BOX_H", 0.004);
	bc.outdir = r->workdir[0] ? r->workdir : NULL;
	FC_TRY(box_run(&bc));
	fc_heat_result *hr = bc.hr;
	fc_vv_check(r, "heat_imbalance", fabs(hr->heat.imbalance), 0.005, 0,
	            FC_VV_MAX);
	fc_vv_check(r, "vapour_imbalance", fabs(hr->vapour.imbalance), 0.005, 0,
	            FC_VV_MAX);
	/* the per-triangle fluxes add up to the fruit's heat flow */
	double qs = 0;
	for (int t = 0; t < hr->ntri_total; t++)
		qs += hr->tri_q[t] * hr->tri_area[t];
	fc_vv_check(r, "triangle_heat_sum", qs, hr->heat.fruit, 1e-9, FC_VV_REL);
	/* every fruit loses heat; the histogram is a distribution */
	double hs = 0, hmin = 1e300;
	for (int b = 0; b < hr->nbody; b++)
		hmin = fmin(hmin, hr->body[b].h);
	for (int i = 0; i < hr->nbins; i++)
		hs += hr->hist[i];
	fc_vv_check(r, "min_fruit_h", hmin, 0, 0, FC_VV_MIN);
	fc_vv_check(r, "histogram_sum", hs, 1, 1e-12, FC_VV_REL);
	fc_status s = FC_OK;
	fc_heat_result_destroy(&bc.hr);
	return s;
}

fc_status fc_vv_ib_lewis(fc_vv_report *r, const fc_vv_opts *o)
{
	(void)o;
	box_case bc;
	memset(&bc, 0, sizeof bc);
	bc.h = fc_vv_env_double("FC_VV_BOX_H", 0.005);
	bc.lewis = 1;
	FC_TRY(box_run(&bc));
	fc_heat_result *hr = bc.hr;
	/* at Le = 1 the normalised fields (T - T_in)/(T_w - T_in) and
	 * (rho_v - rho_v,in)/(rho_v,w - rho_v,in) solve the same problem, so
	 * the field, h and h_m agree: h_m rho c_p / h = 1 */
	fc_heat_opts ho;
	fc_heat_opts_default(&ho);
	double rvin = fc_heat_vapour_density(ho.rh_in, ho.t_in);
	double rvw = ho.aw * fc_heat_vapour_density(1.0, ho.t_fruit);
	double dmax = 0;
	for (size_t q = 0; q < bc.ncell_arr; q++) {
		if (!bc.fluid[q])
			continue;
		double a = (hr->T[q] - ho.t_in) / (ho.t_fruit - ho.t_in);
		double b = (hr->rhov[q] - rvin) / (rvw - rvin);
		dmax = fmax(dmax, fabs(a - b));
	}
	/* 1e-5, not round-off: the two scalars differ by a factor ~1e4 in
	 * magnitude, and the limiters see the signs of near-zero differences */
	fc_vv_check(r, "Le1_field_maxdiff", dmax, 1e-5, 0, FC_VV_MAX);
	fc_vv_check(r, "Le1_hm_rho_cp_over_h",
	            hr->hm_mean * 1.292 * ho.cp / hr->h_mean, 1.0, 1e-6,
	            FC_VV_REL);
	double dtri = 0;
	for (int t = 0; t < hr->ntri_total; t++) {
		double a = hr->tri_h[t] / hr->h_mean,
		       b = hr->tri_hm[t] / hr->hm_mean;
		dtri = fmax(dtri, fabs(a - b));
	}
	fc_vv_check(r, "Le1_triangle_h_norm_maxdiff", dtri, 1e-6, 0, FC_VV_MAX);
	fc_free(bc.fluid);
	fc_heat_result_destroy(&bc.hr);
	return FC_OK;
}

fc_status fc_vv_ib_sphere_offset(fc_vv_report *r, const fc_vv_opts *o)
{
	(void)o;
	/* D/h 15: at D/h 10 a true half-cell shift moves Nu by 2.9 % (see
	 * docs/validation.md) */
	double dh = fc_vv_env_double("FC_VV_OFFSET_DH", 15);
	const double shifts[3][3] = {{0, 0, 0}, {0.5, 0, 0}, {0.23, 0.41, 0.17}};
	double cd[3], nu[3];
	for (int q = 0; q < 3; q++) {
		fc_vv_sphere c;
		fc_vv_sphere_defaults(&c, 100, dh);
		c.quarter = 0;
		c.up = 3;
		c.down = 6;
		c.side = 3;
		memcpy(c.off, shifts[q], sizeof c.off);
		FC_TRY(fc_vv_sphere_run(&c));
		cd[q] = c.cd;
		nu[q] = c.nu;
	}
	fc_vv_check(r, "Cd_shift_x_half_cell", cd[1], cd[0], 0.01, FC_VV_REL);
	fc_vv_check(r, "Nu_shift_x_half_cell", nu[1], nu[0], 0.01, FC_VV_REL);
	fc_vv_check(r, "Cd_shift_xyz", cd[2], cd[0], 0.01, FC_VV_REL);
	fc_vv_check(r, "Nu_shift_xyz", nu[2], nu[0], 0.01, FC_VV_REL);
	return FC_OK;
}

static const char *convergence_kind(double ratio)
{
	if (!(fabs(ratio) < 1))
		return "divergent";
	return ratio >= 0 ? "monotone" : "oscillatory";
}

/* Three grids at Re 100: Cd and Nu, their observed order and the
 * Richardson extrapolation (Celik et al. 2008) against the references.
 * The refinement is systematic: every cell is refined by the same ratio,
 * the graded far field too (its growth factor becomes q^(1/1.5) per
 * level), so that the three grids are one family. */
fc_status fc_vv_ib_sphere_grids(fc_vv_report *r, const fc_vv_opts *o)
{
	(void)o;
	/* refinement ratio 1.5, members 2-4 of the family whose first grid
	 * is D/h 12 with growth 1.12: under the heat's MUSCL the changes of
	 * Nu over D/h 12, 18, 27, 40.5 are 0.47, 1.21 and 0.51 %, of the
	 * order of the position scatter; the first three grids read them as
	 * divergence, the last three as convergence (docs/validation.md) */
	const double dh0 = 12, dh[3] = {18, 27, 40.5};
	double cd[3], nu[3];
	for (int q = 0; q < 3; q++) {
		fc_vv_sphere c;
		fc_vv_sphere_defaults(&c, 100, dh[q]);
		c.growth = pow(c.growth, dh0 / dh[q]);
		FC_TRY(fc_vv_sphere_run(&c));
		cd[q] = c.cd;
		nu[q] = c.nu;
	}
	const double rr = 1.5;
	/* convergence ratio R = e32/e21 of the changes between the grids
	 * (Stern et al. 2001): 0 < R < 1 monotone, -1 < R < 0 oscillatory
	 * convergence, |R| >= 1 divergence. Celik et al. (2008) take the
	 * apparent order from |R| in both convergent cases (constant ratio,
	 * so no q(p) term). */
	double rc = (cd[2] - cd[1]) / (cd[1] - cd[0]);
	double rn = (nu[2] - nu[1]) / (nu[1] - nu[0]);
	double pc = -log(fabs(rc)) / log(rr);
	double pn = -log(fabs(rn)) / log(rr);
	double cde = cd[2] + (cd[2] - cd[1]) / (pow(rr, pc) - 1);
	double nue = nu[2] + (nu[2] - nu[1]) / (pow(rr, pn) - 1);
	fc_log(FC_LOG_INFO, "sphere grids: Cd %.5f %.5f %.5f (R %.3f, %s), "
	       "Nu %.4f %.4f %.4f (R %.3f, %s)", cd[0], cd[1], cd[2], rc,
	       convergence_kind(rc), nu[0], nu[1], nu[2], rn,
	       convergence_kind(rn));
	fc_vv_check(r, "Cd_convergence_ratio_abs", fabs(rc), 1, 0, FC_VV_MAX);
	fc_vv_check(r, "Cd_observed_order", pc, 0.8, 0, FC_VV_MIN);
	fc_vv_check(r, "Cd_extrapolated_vs_1.09", cde, 1.09, 0.03, FC_VV_REL);
	/* Where both changes between the grids are within the scatter of
	 * the sphere's position on the cells (the 1 % of sphere-offset), R
	 * and the order are not defined by the grid (Celik et al. 2008: the
	 * procedure fails when a change is near zero): the grids then have
	 * to agree to that 1 % instead */
	double dn = fmax(fabs(nu[1] - nu[0]), fabs(nu[2] - nu[1])) / nu[2];
	if (dn <= 0.01) {
		fc_vv_check(r, "Nu_largest_change_between_grids", dn, 0.01, 0,
		            FC_VV_MAX);
	} else {
		fc_vv_check(r, "Nu_convergence_ratio_abs", fabs(rn), 1, 0,
		            FC_VV_MAX);
		fc_vv_check(r, "Nu_observed_order", pn, 0.8, 0, FC_VV_MIN);
		fc_vv_check(r, "Nu_extrapolated_vs_Whitaker", nue,
		            nu_whitaker(100, 0.7362), 0.05, FC_VV_REL);
	}
	fc_vv_check(r, "Cd_finest_vs_1.09", cd[2], 1.09, 0.03, FC_VV_REL);
	fc_vv_check(r, "Nu_finest_vs_Whitaker", nu[2], nu_whitaker(100, 0.7362),
	            0.05, FC_VV_REL);
	return FC_OK;
}

/* ------------------------------------------------------------------ turbulent sphere */

/* Re 3000 with 5 % inlet turbulence on two grids whose first cells sit
 * at different y+: Nu against Whitaker on both, and their difference. */
static fc_status sphere_turbulent(fc_vv_report *r, const double dh[2],
                                  int transition)
{
	const double re = fc_vv_env_double("FC_VV_TURB_RE", 3000);
	double nu[2], yp[2], cd[2];
	for (int q = 0; q < 2; q++) {
		fc_vv_sphere c;
		const double dhq = fc_vv_env_double(q ? "FC_VV_TURB_DH1" : "FC_VV_TURB_DH0",
		                              dh[q]);
		fc_vv_sphere_defaults(&c, re, dhq);
		c.turb = (int)fc_vv_env_double("FC_VV_TURB_ON", 1);
		c.wall_ib = (int)fc_vv_env_double("FC_VV_TURB_WALL_IB", 1);
		c.ti = fc_vv_env_double("FC_VV_TURB_TI", 0.05);
		c.tl = fc_vv_env_double("FC_VV_TURB_LEN", 0.1);
		c.off[0] = fc_vv_env_double("FC_VV_TURB_OFFX", 0);
		c.transition = transition;
		FC_TRY(fc_vv_sphere_run(&c));
		nu[q] = c.nu;
		yp[q] = c.yplus;
		cd[q] = c.cd;
		char name[64];
		snprintf(name, sizeof name, "Nu_vs_Whitaker_Dh%g", dhq);
		fc_vv_check(r, name, c.nu, nu_whitaker(re, c.pr), 0.10, FC_VV_REL);
		snprintf(name, sizeof name, "heat_imbalance_Dh%g", dhq);
		fc_vv_check(r, name, fabs(c.imb), 1e-3, 0, FC_VV_MAX);
	}
	/* the grids must put their first cells at different y+ */
	fc_vv_check(r, "yplus_ratio_of_grids", yp[0] / yp[1], 1.5, 0, FC_VV_MIN);
	fc_vv_check(r, "Nu_between_grids", nu[0], nu[1], 0.10, FC_VV_REL);
	fc_vv_check(r, "Cd_between_grids", cd[0], cd[1], 0.10, FC_VV_REL);
	return FC_OK;
}

/* D/h 16 and 36: from D/h 16 on the front's stagnation layer (about
 * 0.016 D thick) lies within a third of a cell or more and Nu changes by
 * 1 % between the grids (docs/validation.md); at D/h 12 it does not */
fc_status fc_vv_ib_sphere_turbulent(fc_vv_report *r, const fc_vv_opts *o)
{
	(void)o;
	const double dh[2] = {16, 36};
	return sphere_turbulent(r, dh, 0);
}

fc_status fc_vv_ib_sphere_transition(fc_vv_report *r, const fc_vv_opts *o)
{
	(void)o;
	const double dh[2] = {16, 36};
	return sphere_turbulent(r, dh, 1);
}

fc_status fc_vv_ib_sphere_turbulent_quick(fc_vv_report *r,
                                          const fc_vv_opts *o)
{
	(void)o;
	const double dh[2] = {8, 16};
	return sphere_turbulent(r, dh, 0);
}
