/* Verification of the transient cooling module (cool). */
#include "validate/validate_impl.h"

#include <math.h>
#include <string.h>

#include "fruitcool/cool.h"
#include "fruitcool/shape.h"

/* Volume-equivalent radius of the seed's apples (~77.6 mm diameter). */
#define VV_R 0.0388

static void quiet_opts(fc_cool_opts *o, fc_cool_model model)
{
	fc_cool_opts_default(o);
	o->model = model;
	o->respiration = 0;
	o->evaporation = 0;
	o->progress = 0;
	o->theta_end = 0.05;
	o->t_max = 1e6;
}

/* Triangle areas of a mesh (caller frees). */
static fc_status tri_areas(const fc_mesh *m, double **out)
{
	double *a;
	FC_ALLOC(a, m->nt);
	for (int t = 0; t < m->nt; t++)
		a[t] = fc_mesh_tri_area(m, t);
	*out = a;
	return FC_OK;
}

#ifdef FC_HAVE_PLPLOT
#include "fruitcool/post.h"
#endif

/* Figure of theta (core, mean) against time [h] for one or two results, and
 * optionally the sphere series (bi > 0). Does nothing without PLplot. */
static fc_status theta_figure(const char *dir, const char *name,
                              const char *title, const fc_cool_result *a,
                              const char *la, const fc_cool_result *b,
                              const char *lb, double bi, double R,
                              double alpha)
{
#ifdef FC_HAVE_PLPLOT
	const fc_cool_result *rs[2] = {a, b};
	const char *ls[2] = {la, lb};
	int nt = 0;
	for (int q = 0; q < 2; q++)
		if (rs[q])
			nt += rs[q]->nt;
	double *buf = fc_malloc((size_t)nt * 6, sizeof *buf);
	FC_CHECK(buf, FC_ERR_NOMEM, "out of memory (figure)");
	fc_fig_series s[6];
	char lab[6][64];
	int ns = 0, off = 0;
	for (int q = 0; q < 2; q++) {
		const fc_cool_result *r = rs[q];
		if (!r)
			continue;
		double dT = r->t_initial - r->t_air;
		double *x = buf + off, *yc = x + r->nt, *ym = yc + r->nt;
		double *sc = ym + r->nt, *sm = sc + r->nt;
		for (int j = 0; j < r->nt; j++) {
			x[j] = r->time[j] / 3600;
			yc[j] = (r->t_core[j] - r->t_air) / dT;
			ym[j] = (r->t_mean[j] - r->t_air) / dT;
			if (bi > 0)
				fc_cool_sphere_series(bi, r->time[j] * alpha / (R * R),
				                      0, 300, &sc[j], &sm[j]);
		}
		snprintf(lab[ns], 64, "%s, core", ls[q]);
		s[ns] = (fc_fig_series){r->nt, x, yc, lab[ns], 1};
		ns++;
		snprintf(lab[ns], 64, "%s, mean", ls[q]);
		s[ns] = (fc_fig_series){r->nt, x, ym, lab[ns], 1};
		ns++;
		if (bi > 0) {
			s[ns++] = (fc_fig_series){r->nt, x, sc, "series, core", 0};
			s[ns++] = (fc_fig_series){r->nt, x, sm, "series, mean", 0};
		}
		off += 5 * r->nt;
	}
	char base[2048];
	fc_status st = fc_path_join(base, sizeof base, dir, name);
	fc_fig_opts fo = {0};
	fo.title = title;
	fo.xlabel = "time [h]";
	fo.ylabel = "theta = (T - T_air) / (T0 - T_air)";
	if (st == FC_OK)
		st = fc_fig_lines(base, &fo, s, ns);
	fc_free(buf);
	return st;
#else
	(void)dir, (void)name, (void)title, (void)a, (void)la, (void)b;
	(void)lb, (void)bi, (void)R, (void)alpha;
	return FC_OK;
#endif
}

/* Largest |theta - theta_series| over the history (core and mean). */
static void series_error(const fc_cool_result *r, double bi, double R,
                         double alpha, double *ec, double *em)
{
	double dT = r->t_initial - r->t_air;
	*ec = *em = 0;
	for (int j = 1; j < r->nt; j++) {
		double fo = r->time[j] * alpha / (R * R), tc, tm;
		fc_cool_sphere_series(bi, fo, 0, 300, &tc, &tm);
		double c = (r->t_core[j] - r->t_air) / dT;
		double m = (r->t_mean[j] - r->t_air) / dT;
		*ec = fmax(*ec, fabs(c - tc));
		*em = fmax(*em, fabs(m - tm));
	}
}

/* One sphere with uniform h, one model: checks against the series. */
static fc_status sphere_case(fc_vv_report *rep, fc_cool_model model, double bi,
                             int voxel_n, const char *dir)
{
	fc_cool_opts o;
	quiet_opts(&o, model);
	o.voxel_n = voxel_n;
	double alpha = o.k / (o.rho * o.cp), R = VV_R;
	fc_cool_fruit f;
	fc_cool_fruit_init(&f);
	fc_mesh *m = NULL;
	double *h = NULL;
	fc_cool_result *r = NULL;
	fc_status st = FC_OK;
	f.id = 1;
	if (model == FC_COOL_VOXEL) {
		FC_TRY_GOTO(st, fc_shape_mesh_sphere(R, 4, &m), done);
		fc_mass_props mp;
		FC_TRY_GOTO(st, fc_mesh_mass_props(m, &mp), done);
		R = cbrt(3 * mp.volume / (4 * FC_PI));
		h = fc_malloc((size_t)m->nt, sizeof *h);
		FC_CHECK_GOTO(st, h, FC_ERR_NOMEM, done, "out of memory");
		for (int t = 0; t < m->nt; t++)
			h[t] = bi * o.k / R;
		f.mesh = m;
		f.ntri = m->nt;
		f.tri_h = h;
		f.centre = mp.centroid;
	} else {
		f.volume = 4.0 / 3.0 * FC_PI * R * R * R;
		f.area = 4 * FC_PI * R * R;
		f.h_mean = bi * o.k / R;
	}
	FC_TRY_GOTO(st, fc_cool_run(&o, 1, &f, &r), done);
	double ec, em;
	series_error(r, bi, R, alpha, &ec, &em);
	const char *mn = model == FC_COOL_VOXEL ? "voxel" : "radial";
	char q[96], title[96];
	snprintf(q, sizeof q, "sphere_%s_Bi%g", mn, bi);
	snprintf(title, sizeof title, "Sphere, Bi = %g: %s model and series",
	         bi, mn);
	FC_TRY_GOTO(st, theta_figure(dir, q, title, r, mn, NULL, NULL, bi, R,
	                             alpha),
	            done);
	snprintf(q, sizeof q, "%s_Bi%g_core_theta_maxerr", mn, bi);
	fc_vv_check(rep, q, ec, 0.01, 0, FC_VV_MAX);
	snprintf(q, sizeof q, "%s_Bi%g_mean_theta_maxerr", mn, bi);
	fc_vv_check(rep, q, em, 0.01, 0, FC_VV_MAX);
	snprintf(q, sizeof q, "%s_Bi%g_t_half_core[s]", mn, bi);
	fc_vv_check(rep, q, r->fruit[0].t_half_core,
	            fc_cool_sphere_time(bi, R, alpha, 0, 0.5), 0.01, FC_VV_REL);
	snprintf(q, sizeof q, "%s_Bi%g_t_78_core[s]", mn, bi);
	fc_vv_check(rep, q, r->fruit[0].t_78_core,
	            fc_cool_sphere_time(bi, R, alpha, 0, 0.125), 0.01, FC_VV_REL);
	snprintf(q, sizeof q, "%s_Bi%g_t_78_mean[s]", mn, bi);
	fc_vv_check(rep, q, r->fruit[0].t_78_mean,
	            fc_cool_sphere_time(bi, R, alpha, -1, 0.125), 0.01,
	            FC_VV_REL);
done:
	fc_cool_result_destroy(&r);
	fc_free(h);
	fc_mesh_destroy(&m);
	return st;
}

fc_status fc_vv_cool_sphere(fc_vv_report *r, const fc_vv_opts *o)
{
	(void)o;
	static const double bis[3] = {0.1, 1, 10};
	for (int i = 0; i < 3; i++)
		FC_TRY(sphere_case(r, FC_COOL_RADIAL, bis[i], 0, r->workdir));
	for (int i = 0; i < 3; i++)
		FC_TRY(sphere_case(r, FC_COOL_VOXEL, bis[i], 24, r->workdir));
	return FC_OK;
}

/* A sphere whose h varies over its surface as in cross-flow (high at the
 * front, low in the wake): h = hbar (1 - a n_x). Runs the voxel model with
 * this h and the radial model with its area mean, returns their 7/8
 * times (core and mean). */
static fc_status nonuniform(const char *figdir, double bi, double a,
                            int voxel_n, double dt_max, double *t78v_c,
                            double *t78v_m, double *t78r_c, double *t78r_m,
                            double *Rout)
{
	fc_cool_opts o;
	quiet_opts(&o, FC_COOL_VOXEL);
	o.voxel_n = voxel_n;
	o.dt_max = dt_max;
	fc_mesh *m = NULL;
	double *h = NULL, *ar = NULL;
	fc_cool_result *r = NULL, *rv = NULL;
	fc_status st = FC_OK;
	FC_TRY(fc_shape_mesh_sphere(VV_R, 4, &m));
	fc_mass_props mp;
	FC_TRY_GOTO(st, fc_mesh_mass_props(m, &mp), done);
	double R = cbrt(3 * mp.volume / (4 * FC_PI)), hbar = bi * o.k / R;
	*Rout = R;
	FC_TRY_GOTO(st, tri_areas(m, &ar), done);
	h = fc_malloc((size_t)m->nt, sizeof *h);
	FC_CHECK_GOTO(st, h, FC_ERR_NOMEM, done, "out of memory");
	for (int t = 0; t < m->nt; t++)
		h[t] = hbar * (1 - a * fc_mesh_tri_normal(m, t).x);
	fc_cool_fruit f;
	fc_cool_fruit_init(&f);
	f.id = 1;
	f.mesh = m;
	f.ntri = m->nt;
	f.tri_h = h;
	f.tri_area = ar;
	f.centre = mp.centroid;
	FC_TRY_GOTO(st, fc_cool_run(&o, 1, &f, &r), done);
	*t78v_c = r->fruit[0].t_78_core;
	*t78v_m = r->fruit[0].t_78_mean;
	rv = r;
	r = NULL;
	o.model = FC_COOL_RADIAL; /* same fruit: the mean of tri_h over A */
	FC_TRY_GOTO(st, fc_cool_run(&o, 1, &f, &r), done);
	*t78r_c = r->fruit[0].t_78_core;
	*t78r_m = r->fruit[0].t_78_mean;
	if (figdir) {
		char name[64], title[128];
		snprintf(name, sizeof name, "nonuniform_Bi%g", bi);
		snprintf(title, sizeof title,
		         "h = hbar (1 - %g n_x), Bi = %g: voxel (local h) and "
		         "radial (mean h)", a, bi);
		FC_TRY_GOTO(st, theta_figure(figdir, name, title, rv, "voxel", r,
		                             "radial", 0, 0, 0),
		            done);
	}
done:
	fc_cool_result_destroy(&r);
	fc_cool_result_destroy(&rv);
	fc_free(h);
	fc_free(ar);
	fc_mesh_destroy(&m);
	return st;
}

fc_status fc_vv_cool_nonuniform(fc_vv_report *r, const fc_vv_opts *o)
{
	(void)o;
	fc_cool_opts d;
	fc_cool_opts_default(&d);
	double alpha = d.k / (d.rho * d.cp), vc, vm, rc, rm, R;
	/* lumped limit (Bi -> 0): any distribution of h cools as its mean */
	FC_TRY(nonuniform(NULL, 0.02, 0.6, 24, 2e4, &vc, &vm, &rc, &rm, &R));
	fc_vv_check(r, "voxel_Bi0.02_nonuniform_t_78_mean[s]", vm,
	            fc_cool_sphere_time(0.02, R, alpha, -1, 0.125), 0.01,
	            FC_VV_REL);
	/* the radial model's error at larger Biot numbers: measured against
	 * the voxel model on two grids (their difference bounds the voxel
	 * model's own error); the 8 % envelope is documented, not derived */
	static const double bis[3] = {0.1, 1, 10};
	for (int i = 0; i < 3; i++) {
		char q[96];
		double vc2, vm2;
		/* steps grow past the default cap where cooling is slow; the
		 * dtheta control keeps them accurate */
		double dtm = bis[i] < 0.5 ? 4000 : 600;
		FC_TRY(nonuniform(NULL, bis[i], 0.6, 24, dtm, &vc, &vm, &rc, &rm, &R));
		FC_TRY(nonuniform(r->workdir, bis[i], 0.6, 32, dtm, &vc2, &vm2, &rc, &rm, &R));
		snprintf(q, sizeof q, "voxel24_vs_32_Bi%g_t_78_core_relerr", bis[i]);
		fc_vv_check(r, q, fabs(vc - vc2) / vc2, 0.01, 0, FC_VV_MAX);
		snprintf(q, sizeof q, "radial_vs_voxel_Bi%g_t_78_core_relerr",
		         bis[i]);
		fc_vv_check(r, q, fabs(rc - vc2) / vc2, 0.08, 0, FC_VV_MAX);
		snprintf(q, sizeof q, "radial_vs_voxel_Bi%g_t_78_mean_relerr",
		         bis[i]);
		fc_vv_check(r, q, fabs(rm - vm2) / vm2, 0.08, 0, FC_VV_MAX);
	}
	return FC_OK;
}

/* A mixed set of fruit (synthetic apples and spheres) with non-uniform h,
 * evaporation, respiration and the air heat balance: the heat removed from
 * the fruit against the time integral of their surface heat flow. */
fc_status fc_vv_cool_balance(fc_vv_report *r, const fc_vv_opts *o)
{
	(void)o;
	enum { NF = 6 };
	fc_mesh *m[NF] = {0};
	double *h[NF] = {0}, *hmv[NF] = {0};
	fc_cool_fruit f[NF];
	fc_cool_result *res = NULL;
	fc_status st = FC_OK;
	fc_synth_apple ap = fc_synth_braeburn();
	for (int i = 0; i < NF; i++) {
		fc_cool_fruit_init(&f[i]);
		if (i < 3)
			FC_TRY_GOTO(st, fc_synth_apple_mesh(&ap, 7, (uint64_t)i, 3,
			                                    &m[i]),
			            done);
		else
			FC_TRY_GOTO(st, fc_shape_mesh_sphere(0.034 + 0.003 * i, 3,
			                                     &m[i]),
			            done);
		fc_mass_props mp;
		FC_TRY_GOTO(st, fc_mesh_mass_props(m[i], &mp), done);
		fc_vec3 shift = fc_v3(0.08 * i, 0, 0);
		fc_mesh_transform(m[i], 1.0, fc_quat_identity(),
		                  fc_v3_sub(shift, mp.centroid));
		h[i] = fc_malloc((size_t)m[i]->nt, sizeof(double));
		hmv[i] = fc_malloc((size_t)m[i]->nt, sizeof(double));
		FC_CHECK_GOTO(st, h[i] && hmv[i], FC_ERR_NOMEM, done,
		              "out of memory");
		double hb = 10 + 8 * i;
		for (int t = 0; t < m[i]->nt; t++) {
			double nx = fc_mesh_tri_normal(m[i], t).x;
			h[i][t] = hb * (1 - 0.5 * nx);
			/* Chilton-Colburn: h_m = h / (rho c_p Le^(2/3)) */
			hmv[i][t] = h[i][t] / (1.292 * 1006 * 0.85);
		}
		f[i].id = i + 1;
		f[i].mesh = m[i];
		f[i].ntri = m[i]->nt;
		f[i].tri_h = h[i];
		f[i].tri_hm = hmv[i];
		f[i].centre = shift;
	}
	for (int model = 0; model < 2; model++) {
		fc_cool_opts co;
		fc_cool_opts_default(&co);
		co.model = (fc_cool_model)model;
		co.progress = 0;
		co.voxel_n = 16;
		co.air = FC_COOL_AIR_BALANCE;
		co.air_mass_flow = 0.01;
		co.air_layers = NF;
		co.respiration = 1;
		co.evaporation = 1;
		FC_TRY_GOTO(st, fc_cool_run(&co, NF, f, &res), done);
		const char *mn = model ? "voxel" : "radial";
		char q[96];
		snprintf(q, sizeof q, "%s_balance_error_max", mn);
		fc_vv_check(r, q, res->balance_error_max, 0.01, 0, FC_VV_MAX);
		snprintf(q, sizeof q, "%s_balance_error_total", mn);
		fc_vv_check(r, q, res->balance_error_total, 0.01, 0, FC_VV_MAX);
		snprintf(q, sizeof q, "%s_all_reached_78", mn);
		fc_vv_check(r, q, res->reached, 1, 0, FC_VV_MIN);
		fc_cool_result_destroy(&res);
	}
	/* the air balance against an exact reference: identical spheres in
	 * one slab see T_air = T_in + Q / (2 m c_p), i.e. a Robin condition
	 * with h_eff = h / (1 + NTU/2), NTU = n h A / (m c_p): the series
	 * solution with Bi_eff */
	{
		fc_cool_fruit g[4];
		double R = VV_R, h0 = 25, mdot = 0.004;
		for (int i = 0; i < 4; i++) {
			fc_cool_fruit_init(&g[i]);
			g[i].volume = 4.0 / 3.0 * FC_PI * R * R * R;
			g[i].area = 4 * FC_PI * R * R;
			g[i].h_mean = h0;
			g[i].id = i + 1;
		}
		fc_cool_opts co;
		quiet_opts(&co, FC_COOL_RADIAL);
		co.air = FC_COOL_AIR_BALANCE;
		co.air_mass_flow = mdot;
		co.air_layers = 1;
		FC_TRY_GOTO(st, fc_cool_run(&co, 4, g, &res), done);
		double ntu = 4 * h0 * g[0].area / (mdot * co.air_cp);
		double bi = h0 / (1 + 0.5 * ntu) * R / co.k;
		double alpha = co.k / (co.rho * co.cp);
		fc_vv_check(r, "air_balance_NTU_t_78_core[s]",
		            res->fruit[0].t_78_core,
		            fc_cool_sphere_time(bi, R, alpha, 0, 0.125), 0.01,
		            FC_VV_REL);
		fc_vv_check(r, "air_balance_NTU_t_half_mean[s]",
		            res->fruit[3].t_half_mean,
		            fc_cool_sphere_time(bi, R, alpha, -1, 0.5), 0.01,
		            FC_VV_REL);
		fc_cool_result_destroy(&res);
	}
done:
	fc_cool_result_destroy(&res);
	for (int i = 0; i < NF; i++) {
		fc_mesh_destroy(&m[i]);
		fc_free(h[i]);
		fc_free(hmv[i]);
	}
	return st;
}

/* ------------------------------------------------------------- conjugate */

/* The conjugate cooling of one sphere in air (the Re 100 sphere of the
 * sphere cases, quarter domain): before every time step the air is solved
 * on the frozen flow with the fruit's current surface temperatures, and
 * each triangle gets the air temperature that, with its steady h, gives
 * the solved flux q: ta = T_s - q / h; the voxel model conducts the heat
 * inside the fruit. The quarter domain has symmetry
 * planes y = 0 and z = 0 through the centre: the flux of a triangle is
 * folded over its four mirror images. */
typedef struct conj_ctx {
	fc_flow *f;
	const fc_ib *ib;
	fc_heat_opts ho;
	const fc_mesh *m;
	int nt;
	int *img;          /* 4 nt: each triangle's mirror images (itself first) */
	double *tw, *T;    /* nt surface temperatures; the last air field */
	const double *T0;  /* the isothermal solve's field */
	double *area;      /* nt */
	int freeze;        /* 1: solve the air but keep h (the frozen model) */
	double hfloor;     /* smallest h of the linearisation */
	int solves, iters;
	double wall_s;
	double h_first, dh_max; /* first mean h; largest |h/h_first - 1| */
	double t_last, q_last, e_air; /* air side: time integral of the heat
	                               * carried off [J] (trapezoidal) */
} conj_ctx;

/* Fold per-area triangle values over the mirror images. */
static double folded(const conj_ctx *c, const double *v, int t)
{
	double s = 0;
	for (int q = 0; q < 4; q++)
		s += v[c->img[4 * t + q]];
	return s;
}

static fc_status conj_update(void *user, double t, int n,
                             const fc_cool_surface *s)
{
	conj_ctx *c = user;
	FC_CHECK(n == 1 && s[0].ns == c->nt, FC_ERR_ARG,
	         "sphere-conjugate: the voxel surface is not the mesh");
	memcpy(c->tw, s[0].ts, (size_t)c->nt * sizeof *c->tw);
	fc_heat_result *hr = NULL;
	double t0 = fc_time_now();
	if (!c->solves) /* each run starts from the isothermal fruit's field */
		memcpy(c->T, c->T0, fc_flow_grid(c->f)->ntot * sizeof *c->T);
	FC_TRY(fc_heat_resolve(c->f, c->ib, &c->ho, c->tw, c->T, &hr));
	c->wall_s += fc_time_now() - t0;
	c->solves++;
	c->iters += hr->iterations;
	double sq = 0, sdt = 0;
	for (int i = 0; i < c->nt; i++) {
		double q = folded(c, hr->tri_q, i), dT = c->tw[i] - c->ho.t_in;
		if (!c->freeze) {
			/* the steady h stays (floored: a positive self-conductance);
			 * the element exchanges with the air temperature that gives
			 * the solved flux */
			if (s[0].h[i] < c->hfloor)
				s[0].h[i] = c->hfloor;
			s[0].ta[i] = c->tw[i] - q / s[0].h[i];
		}
		sq += c->area[i] * q;
		sdt += c->area[i] * dT;
	}
	double hm = sq / sdt; /* the mean h referenced to the inlet */
	{
		double tmin = 1e300, tmax = -1e300, hmin = 1e300, hmax = -1e300;
		for (int i = 0; i < c->nt; i++) {
			tmin = fmin(tmin, c->tw[i]);
			tmax = fmax(tmax, c->tw[i]);
			hmin = fmin(hmin, s[0].h[i]);
			hmax = fmax(hmax, s[0].h[i]);
		}
		fc_log(FC_LOG_DEBUG, "sphere-conjugate t %g: T_s %g .. %g, h %g .. "
		       "%g, mean h %g, %d iterations", t, tmin, tmax, hmin, hmax,
		       hm, hr->iterations);
	}
	if (c->solves == 1)
		c->h_first = hm;
	c->dh_max = fmax(c->dh_max, fabs(hm / c->h_first - 1));
	/* the heat the air carries out of the whole domain (4 quarters), in
	 * the air's own units (rho c_p = 1 here) */
	double qa = 4 * hr->heat.air;
	if (c->solves > 1)
		c->e_air += 0.5 * (t - c->t_last) * (qa + c->q_last);
	c->t_last = t;
	c->q_last = qa;
	fc_heat_result_destroy(&hr);
	return FC_OK;
}

/* What the case measures, per solid conductivity. */
typedef struct conj_run {
	double ratio;            /* k_solid / k_air */
	double bi;               /* h_iso R / k_solid */
	double t78c[3], t78m[3]; /* conjugate, voxel with steady h, radial */
	double balance_air;
	double balance_frozen;   /* the air's heat against the fruit's, steady h */
	double t78c_fine;        /* conjugate with dtheta / 2 (0: not run) */
	int steps;
	double wall_s;
} conj_run;

typedef struct conj_case {
	int nrun;
	conj_run run[4];
	double dtheta;
	int halve;               /* 1: also the conjugate with dtheta / 2 */
	double nu;               /* of the isothermal sphere (4 quarters) */
	const char *figdir;
} conj_case;

/* One coupled run (freeze: the air is solved but h stays); `balance`: the
 * heat the air carried off against the heat the fruit lost. */
static fc_status conj_cool(conj_ctx *c, const fc_cool_opts *o,
                           const fc_cool_fruit *fr, int freeze,
                           fc_cool_result **res, double *balance)
{
	fc_cool_opts oc = *o;
	oc.air = FC_COOL_AIR_CONJUGATE;
	oc.surface_fn = conj_update;
	oc.surface_user = c;
	c->freeze = freeze;
	c->solves = c->iters = 0;
	c->wall_s = c->dh_max = c->e_air = 0;
	FC_TRY(fc_cool_run(&oc, 1, fr, res));
	/* the coupling was called once more at the end: e_air covers the run
	 * (no evaporation, no respiration: all the heat is convective) */
	double lost = (*res)->fruit[0].heat_removed;
	*balance = fabs(c->e_air - lost) / lost;
	fc_log(FC_LOG_INFO, "sphere-conjugate (%s): %d air solves, %d "
	       "iterations, %.1f s; mean h moved %.2f %%",
	       freeze ? "frozen h" : "coupled", c->solves, c->iters, c->wall_s,
	       100 * c->dh_max);
	return FC_OK;
}

static fc_status conj_after(void *user, fc_vv_sphere *sc, fc_flow *f,
                            const fc_ib *ib, const fc_heat_opts *ho,
                            const fc_heat_result *hr)
{
	conj_case *cc = user;
	fc_status st = FC_OK;
	conj_ctx c;
	memset(&c, 0, sizeof c);
	fc_cool_result *res[3] = {NULL, NULL, NULL};
	double *hiso = NULL;
	c.f = f;
	c.ib = ib;
	c.ho = *ho;
	c.T0 = hr->T;
	FC_TRY(fc_grid_alloc(fc_flow_grid(f), &c.T));
	/* a step moves the flows by ~dtheta: left to move by a hundredth of
	 * that is ample (as the study's coupling; dtheta 0.01 here) */
	c.ho.qtol = fmax(ho->qtol, 1e-4);
	c.ho.tol = fmax(ho->tol, 1e-8);
	c.ho.max_iter = 300;
	c.ho.quiet = 1;
	c.m = fc_ib_body_mesh(ib, 0);
	c.nt = c.m->nt;
	cc->nu = sc->nu;
	c.img = fc_malloc(4 * (size_t)c.nt, sizeof *c.img);
	c.tw = fc_calloc((size_t)c.nt, sizeof *c.tw);
	hiso = fc_calloc((size_t)c.nt, sizeof *hiso);
	FC_CHECK_GOTO(st, c.img && c.tw && hiso, FC_ERR_NOMEM, done,
	              "out of memory");
	FC_TRY_GOTO(st, tri_areas(c.m, &c.area), done);
	{
		/* mirror images by the nearest centroid: the icosphere is
		 * symmetric about the coordinate planes through its centre */
		fc_vec3 *ce = fc_malloc((size_t)c.nt, sizeof *ce);
		FC_CHECK_GOTO(st, ce, FC_ERR_NOMEM, done, "out of memory");
		fc_mass_props mp;
		FC_TRY_GOTO(st, fc_mesh_mass_props(c.m, &mp), done);
		for (int t = 0; t < c.nt; t++) {
			const int *v = c.m->t + 3 * t;
			fc_vec3 x = fc_v3_add(fc_v3_add(c.m->v[v[0]], c.m->v[v[1]]),
			                      c.m->v[v[2]]);
			ce[t] = fc_v3_sub(fc_v3_scale(x, 1.0 / 3), mp.centroid);
		}
		double worst = 0;
		for (int t = 0; t < c.nt; t++)
			for (int q = 0; q < 4; q++) {
				fc_vec3 x = fc_v3(ce[t].x, q & 1 ? -ce[t].y : ce[t].y,
				                  q & 2 ? -ce[t].z : ce[t].z);
				double bd = 1e300;
				int best = t;
				for (int u = 0; u < c.nt && q; u++) {
					double d = fc_v3_norm2(fc_v3_sub(ce[u], x));
					if (d < bd) {
						bd = d;
						best = u;
					}
				}
				c.img[4 * t + q] = best;
				if (q)
					worst = fmax(worst, sqrt(bd));
			}
		fc_free(ce);
		FC_CHECK_GOTO(st, worst < 1e-9, FC_ERR_ARG, done,
		              "sphere-conjugate: the sphere's mesh is not "
		              "symmetric (%g)", worst);
	}
	/* the steady h of the isothermal fruit, folded (t_fruit - t_in = 1) */
	double dT0 = ho->t_fruit - ho->t_in;
	for (int t = 0; t < c.nt; t++)
		hiso[t] = folded(&c, hr->tri_q, t) / dT0;
	double hmean = 0, A = 0;
	for (int t = 0; t < c.nt; t++) {
		hmean += c.area[t] * hiso[t];
		A += c.area[t];
	}
	hmean /= A;
	c.hfloor = 0.2 * hmean;
	fc_mass_props mp;
	FC_TRY_GOTO(st, fc_mesh_mass_props(c.m, &mp), done);
	double R = cbrt(3 * mp.volume / (4 * FC_PI));
	for (int k = 0; k < cc->nrun; k++) {
		conj_run *cr = &cc->run[k];
		fc_cool_opts o;
		quiet_opts(&o, FC_COOL_VOXEL);
		o.k = cr->ratio * ho->k;
		/* apple flesh / air volumetric heat capacity ~ 3.1e6 / 1.3e3 */
		o.rho = 2400;
		o.cp = ho->cp;
		o.t_initial = ho->t_fruit;
		o.t_air = ho->t_in;
		o.theta_end = 0.11;
		o.t_max = 1e9;
		o.dt_max = 1e9;
		o.dtheta = cc->dtheta;
		o.voxel_n = 24;
		cr->bi = hmean * R / o.k;
		fc_cool_fruit fr;
		fc_cool_fruit_init(&fr);
		fr.id = 1;
		fr.mesh = c.m;
		fr.ntri = c.nt;
		fr.tri_h = hiso;
		fr.tri_area = c.area;
		fr.centre = mp.centroid;
		/* 1: the documented approximation, local steady h (voxel); the
		 * air is solved on its surface temperatures too, to measure how
		 * far its heat flow is from what the air actually takes */
		FC_TRY_GOTO(st, conj_cool(&c, &o, &fr, 1, &res[1],
		                          &cr->balance_frozen), done);
		/* 2: the study's default, mean steady h (radial) */
		o.model = FC_COOL_RADIAL;
		FC_TRY_GOTO(st, fc_cool_run(&o, 1, &fr, &res[2]), done);
		o.model = FC_COOL_VOXEL;
		/* 0: conjugate */
		double t0 = fc_time_now();
		FC_TRY_GOTO(st, conj_cool(&c, &o, &fr, 0, &res[0],
		                          &cr->balance_air), done);
		cr->wall_s = fc_time_now() - t0;
		for (int q = 0; q < 3; q++) {
			cr->t78c[q] = res[q]->fruit[0].t_78_core;
			cr->t78m[q] = res[q]->fruit[0].t_78_mean;
		}
		cr->steps = res[0]->steps;
		if (cc->halve) {
			/* the lag of the coupling (h from the start of each step) */
			fc_cool_opts o2 = o;
			o2.dtheta = 0.5 * o.dtheta;
			fc_cool_result *rf = NULL;
			double bf;
			FC_TRY_GOTO(st, conj_cool(&c, &o2, &fr, 0, &rf, &bf),
			            done);
			cr->t78c_fine = rf->fruit[0].t_78_core;
			fc_cool_result_destroy(&rf);
		}
		fc_log(FC_LOG_INFO,
		       "sphere-conjugate k_s/k_a %g, Bi %.3f: t_7/8 core %.1f "
		       "(conjugate) %.1f (voxel, steady h) %.1f (radial); %d steps; "
		       "air balance %.2e (steady h: %.2e), %.1f s",
		       cr->ratio, cr->bi, cr->t78c[0], cr->t78c[1], cr->t78c[2],
		       cr->steps, cr->balance_air, cr->balance_frozen, cr->wall_s);
		if (cc->figdir) {
			char name[64], title[128];
			snprintf(name, sizeof name, "conjugate_Bi%.2g", cr->bi);
			snprintf(title, sizeof title,
			         "sphere in air, Re 100, Bi = %.2g: conjugate and "
			         "steady h (voxel)", cr->bi);
			FC_TRY_GOTO(st, theta_figure(cc->figdir, name, title, res[0],
			                             "conjugate", res[1],
			                             "steady h", 0, 0, 0),
			            done);
		}
		for (int q = 0; q < 3; q++)
			fc_cool_result_destroy(&res[q]);
	}
done:
	for (int q = 0; q < 3; q++)
		fc_cool_result_destroy(&res[q]);
	fc_free(c.img);
	fc_free(c.tw);
	fc_free(c.area);
	fc_grid_free(&c.T);
	fc_free(hiso);
	return st;
}

/* Run the case for the solid conductivities in cc on D/h `dh` and check. */
static fc_status conjugate_check(fc_vv_report *r, conj_case *cc, double dh)
{
	cc->figdir = r->workdir;
	fc_vv_sphere sc;
	fc_vv_sphere_defaults(&sc, 100, dh);
	sc.after = conj_after;
	sc.user = cc;
	FC_TRY(fc_vv_sphere_run(&sc));
	for (int k = 0; k < cc->nrun; k++) {
		const conj_run *cr = &cc->run[k];
		char q[128];
		/* the coupling is consistent: what leaves the fruit is what the
		 * air carries away */
		snprintf(q, sizeof q, "Bi%.2g_air_vs_fruit_heat", cr->bi);
		fc_vv_check(r, q, cr->balance_air, 0.01, 0, FC_VV_MAX);
		/* the study's model (radial, mean steady h) against the
		 * conjugate cooling: within the radial model's documented
		 * envelope (cool-nonuniform, 8 %) */
		snprintf(q, sizeof q, "Bi%.2g_radial_vs_conjugate_t78_core",
		         cr->bi);
		fc_vv_check(r, q, fabs(cr->t78c[2] / cr->t78c[0] - 1), 0.08, 0,
		            FC_VV_MAX);
		snprintf(q, sizeof q, "Bi%.2g_radial_vs_conjugate_t78_mean",
		         cr->bi);
		fc_vv_check(r, q, fabs(cr->t78m[2] / cr->t78m[0] - 1), 0.08, 0,
		            FC_VV_MAX);
		/* the local steady h (voxel) is further off; its error is what
		 * its heat flow misses of the air's (the frozen run's air
		 * balance): the two agree within a quarter where the surface
		 * resistance dominates (t ~ 1/Q); at larger Biot numbers the
		 * internal resistance takes over and the time moves less than
		 * the flow (Bi 4: 8.9 % against 19.6 %), so it is not checked */
		if (cr->bi < 2) {
			snprintf(q, sizeof q,
			         "Bi%.2g_steady_local_h_t78_core_error_vs_its_heat_flow_"
			         "error", cr->bi);
			fc_vv_check(r, q, fabs(cr->t78c[1] / cr->t78c[0] - 1),
			            cr->balance_frozen, 0.25, FC_VV_REL);
		}
		if (cr->t78c_fine > 0) {
			snprintf(q, sizeof q, "Bi%.2g_conjugate_t78_core_dtheta_halved",
			         cr->bi);
			fc_vv_check(r, q, fabs(cr->t78c_fine / cr->t78c[0] - 1), 0.005,
			            0, FC_VV_MAX);
		}
	}
	return FC_OK;
}

fc_status fc_vv_cool_conjugate(fc_vv_report *r, const fc_vv_opts *o)
{
	(void)o;
	conj_case cc;
	memset(&cc, 0, sizeof cc);
	cc.nrun = 1;
	cc.run[0].ratio = 3.5; /* Bi ~ 1 */
	cc.dtheta = 0.01;
	return conjugate_check(r, &cc, 16);
}

fc_status fc_vv_cool_conjugate_grids(fc_vv_report *r, const fc_vv_opts *o)
{
	(void)o;
	conj_case cc;
	memset(&cc, 0, sizeof cc);
	cc.nrun = 3;
	cc.run[0].ratio = 18;  /* apple flesh / air: Bi ~ 0.2 */
	cc.run[1].ratio = 3.5; /* Bi ~ 1 */
	cc.run[2].ratio = 0.875; /* Bi ~ 4 */
	cc.dtheta = 0.01;
	cc.halve = 1;
	return conjugate_check(r, &cc, 24);
}
