/* The SIMPLE(C) iteration, the run loop with convergence and divergence
 * tests, progress and output, and derived quantities. */
#include "flow/flow_impl.h"

#include <stdio.h>
#include <string.h>

static void copy_field(const fc_grid *g, double *dst, const double *src,
                       long omp_min)
{
	long n = (long)g->ntot;
#pragma omp parallel for schedule(static) if (n > omp_min)
	for (long q = 0; q < n; q++)
		dst[q] = src[q];
}

/* Blocked face P of component c: u = 0, no velocity correction. */
static inline void block_row(fc_flow *f, int c, long P)
{
	f->ap[P] = 1;
	f->b[P] = 0;
	for (int q = 0; q < 6; q++)
		f->an[q][P] = 0;
	f->D[c][P] = 0;
	f->us[c][P] = 0;
}

/* The blocked faces of component c over [lo, hi); with seg (its runs
 * over the same box), the faces between its runs. */
static void apply_mask(fc_flow *f, int c, const int lo[3], const int hi[3],
                       const fc_lineseg *seg)
{
	const fc_grid *g = f->g;
	const long st[3] = {1, g->sx, (long)g->sx * g->sy};
	const int ni = hi[0] - lo[0], nj = hi[1] - lo[1], nk = hi[2] - lo[2];
	for (long L = 0; L < (long)nj * nk; L++) {
		int j = lo[1] + (int)(L % nj), k = lo[2] + (int)(L / nj);
		long base = (long)FC_IDX_RAW(g, lo[0], j, k);
		if (!seg) {
			for (int i = 0; i < ni; i++)
				if (fc_flow_face_blocked(f, c, base + i, st[c]))
					block_row(f, c, base + i);
			continue;
		}
		int i = 0;
		for (long r = seg->off[L]; r <= seg->off[L + 1]; r++) {
			int end = r < seg->off[L + 1] ? seg->run[2 * r] : ni;
			for (; i < end; i++)
				block_row(f, c, base + i);
			if (r < seg->off[L + 1])
				i = seg->run[2 * r + 1];
		}
	}
}

void fc_flow_lineseg_free(fc_flow *f)
{
	for (int c = 0; c < 3; c++) {
		fc_free(f->seg[c].off);
		fc_free(f->seg[c].run);
		memset(&f->seg[c], 0, sizeof f->seg[c]);
	}
}

fc_status fc_flow_lineseg_build(fc_flow *f, int c, const int lo[3],
                                const int hi[3])
{
	fc_lineseg *s = &f->seg[c];
	if (s->valid && !memcmp(s->lo, lo, sizeof s->lo) &&
	    !memcmp(s->hi, hi, sizeof s->hi))
		return FC_OK;
	const fc_grid *g = f->g;
	const long st[3] = {1, g->sx, (long)g->sx * g->sy};
	fc_free(s->off);
	fc_free(s->run);
	memset(s, 0, sizeof *s);
	const int ni = hi[0] - lo[0], nj = hi[1] - lo[1], nk = hi[2] - lo[2];
	if (ni <= 0 || nj <= 0 || nk <= 0)
		return FC_OK;
	const long nlines = (long)nj * nk;
	s->off = fc_calloc((size_t)nlines + 1, sizeof *s->off);
	FC_CHECK(s->off, FC_ERR_NOMEM, "flow: out of memory");
	/* pass 0 counts the runs, pass 1 stores them */
	for (int pass = 0; pass < 2; pass++) {
		long nr = 0;
		for (long L = 0; L < nlines; L++) {
			int j = lo[1] + (int)(L % nj), k = lo[2] + (int)(L / nj);
			long base = (long)FC_IDX_RAW(g, lo[0], j, k);
			if (pass == 0)
				s->off[L] = nr;
			int open = 0;
			for (int i = 0; i <= ni; i++) {
				int o = i < ni && !fc_flow_face_blocked(f, c, base + i, st[c]);
				if (o && !open && pass)
					s->run[2 * nr] = i;
				if (!o && open) {
					if (pass)
						s->run[2 * nr + 1] = i;
					nr++;
				}
				open = o;
			}
		}
		if (pass == 0) {
			s->off[nlines] = nr;
			s->run = fc_malloc((size_t)(2 * nr + 2), sizeof *s->run);
			FC_CHECK(s->run, FC_ERR_NOMEM, "flow: out of memory");
		}
	}
	memcpy(s->lo, lo, sizeof s->lo);
	memcpy(s->hi, hi, sizeof s->hi);
	s->valid = 1;
	return FC_OK;
}

/* Weights of a projection where no iteration has set D (a state read from
 * file): one on every open face that is an unknown, zero elsewhere. */
fc_status fc_flow_uniform_D(fc_flow *f)
{
	const fc_grid *g = f->g;
	for (int c = 0; c < 3; c++) {
		int lo[3], hi[3];
		fc_flow_unknowns(f, (fc_grid_loc)c, lo, hi);
		fc_grid_fill(g, f->D[c], 0.0);
		for (int k = lo[2]; k < hi[2]; k++)
			for (int j = lo[1]; j < hi[1]; j++)
				for (int i = lo[0]; i < hi[0]; i++)
					f->D[c][FC_IDX_RAW(g, i, j, k)] = 1.0;
		if (f->solid || f->fblock[c])
			apply_mask(f, c, lo, hi, NULL);
		if (g->nranks > 1)
			FC_TRY(fc_grid_halo(g, (fc_grid_loc)c, f->D[c]));
	}
	return FC_OK;
}

static double cells_owned(const int lo[3], const int hi[3])
{
	return (double)(hi[0] - lo[0]) * (hi[1] - lo[1]) * (hi[2] - lo[2]);
}

/* Selective frequency damping @cite{akervik2006}: the momentum rows are
 * pulled towards the filtered velocity (fc_flow_relax), which follows the
 * velocity through a first-order low-pass filter of sfd_width
 * iterations. A fresh run, or a state without the filter, starts it at
 * the velocity (its NaN entries: those not read). */
static void sfd_start(fc_flow *f)
{
	long n = (long)f->g->ntot;
	for (int c = 0; c < 3; c++)
		for (long q = 0; q < n; q++)
			if (isnan(f->sfd[c][q]))
				f->sfd[c][q] = f->u[c][q];
	f->sfd_live = 1;
}

static void sfd_filter(fc_flow *f)
{
	long n = (long)f->g->ntot;
	const double w = 1.0 / f->o.sfd_width;
	for (int c = 0; c < 3; c++) {
		double *ub = f->sfd[c];
		const double *u = f->u[c];
#pragma omp parallel for schedule(static) if (n > f->omp_min)
		for (long q = 0; q < n; q++)
			ub[q] += w * (u[q] - ub[q]);
	}
}

/* The relaxed deferred correction of component c before its first
 * assembly in this process: read from a state (no NaN left among the
 * unknowns: it goes on from there), or not (the assembly takes its own
 * correction). Ghost entries, which no assembly reads, are zeroed. */
static void dc_start(fc_flow *f, int c, const int lo[3], const int hi[3])
{
	const fc_grid *g = f->g;
	double *d = f->dcm[c];
	int read = 1;
	for (int k = lo[2]; k < hi[2] && read; k++)
		for (int j = lo[1]; j < hi[1] && read; j++)
			for (int i = lo[0]; i < hi[0]; i++)
				if (isnan(d[FC_IDX_RAW(g, i, j, k)])) {
					read = 0;
					break;
				}
	for (size_t q = 0; q < g->ntot; q++)
		if (!read || isnan(d[q]))
			d[q] = 0;
	f->dcm_live[c] = read;
}

fc_status fc_flow_iterate(fc_flow *f, fc_flow_iter *it)
{
	const fc_grid *g = f->g;
	double t0 = fc_time_now();
	memset(it, 0, sizeof *it);
	if (f->sfd[0] && !f->sfd_live)
		sfd_start(f);
	for (int c = 0; c < 3; c++) {
		int lo[3], hi[3];
		fc_flow_unknowns(f, (fc_grid_loc)c, lo, hi);
		double n = cells_owned(lo, hi);
		double ta = fc_time_now();
		/* the open faces' runs: the assembly and the sweeps skip the
		 * blocked faces, whose rows apply_mask sets */
		const fc_lineseg *seg = NULL;
		if (f->solid || f->fblock[c]) {
			FC_TRY(fc_flow_lineseg_build(f, c, lo, hi));
			seg = &f->seg[c];
		}
		copy_field(g, f->us[c], f->u[c], f->omp_min);
		if (f->dcm[c] && !f->dcm_live[c])
			dc_start(f, c, lo, hi);
		fc_flow_assemble_transport(f, &f->geo[c], f->u[c],
		                           f->mu_uniform ? NULL : f->mu, f->o.mu,
		                           f->o.scheme, lo, hi, seg);
		f->dcm_live[c] = f->dcm[c] != NULL;
		fc_flow_fold_momentum(f, c, lo, hi);
		if (!f->mu_uniform)
			fc_flow_visc_transpose(f, c, lo, hi, seg);
		for (int k = 0; k < f->nhooks; k++) {
			if (!f->hooks[k].momentum)
				continue;
			fc_flow_eq eq;
			memset(&eq, 0, sizeof eq);
			eq.var = c;
			eq.loc = (fc_grid_loc)c;
			memcpy(eq.lo, lo, sizeof eq.lo);
			memcpy(eq.hi, hi, sizeof eq.hi);
			eq.ap = f->ap;
			for (int q = 0; q < 6; q++)
				eq.an[q] = f->an[q];
			eq.b = f->b;
			eq.x = f->u[c];
			FC_TRY(f->hooks[k].momentum(f->hooks[k].user, f, &eq));
		}
		/* the blocked faces' rows (u = 0 whatever the assembly and the
		 * hooks gave), which add nothing to the residual and which the
		 * relaxation over the runs leaves as they are */
		if (seg)
			apply_mask(f, c, lo, hi, seg);
		FC_TRY(fc_flow_relax(f, c, f->u[c], f->o.relax_u, 1, f->uref,
		                     lo, hi, seg, &it->res[c]));
		double tb = fc_time_now();
		FC_TRY(fc_flow_line_sweeps_runs(f, (fc_grid_loc)c, f->us[c], lo, hi,
		                                f->o.momentum_sweeps, seg));
		if (g->nranks > 1)
			FC_TRY(fc_grid_halo(g, (fc_grid_loc)c, f->D[c]));
		double tc = fc_time_now();
		f->tm.massemble += tb - ta;
		f->tm.msolve += tc - tb;
		f->tm.bytes_massemble += n * (16 + 96 + 96 +
		                              (f->mu_uniform ? 0 : 8));
		f->tm.bytes_msolve += n * 80.0 * f->o.momentum_sweeps;
	}
	f->have_D = 1;
	double td = fc_time_now();
	FC_TRY(fc_flow_assemble_pressure(f, &it->res[3]));
	double te = fc_time_now();
	int rebuild = f->iter % f->o.p_setup_every == 0;
	FC_TRY(fc_psolver_solve(f, f->ps, f->pc, rebuild, &it->p_iter,
	                        &it->p_res));
	double tf = fc_time_now();
	FC_TRY(fc_flow_correct(f));
	if (f->sfd[0])
		sfd_filter(f);
	double tg = fc_time_now();
	f->tm.passemble += (te - td) + (tg - tf);
	f->tm.psolve += tf - te;
	f->tm.bytes_passemble += (double)fc_grid_cells(g) * (112 + 104);
	f->iter++;
	it->iter = f->iter;
	/* monitors and their change over the window */
	int W = f->o.monitor_window;
	int slot = f->iter % (W + 1);
	it->nmon = f->nmon;
	it->dmon = 0;
	for (int q = 0; q < f->nmon; q++) {
		double m = f->mon_fn[q](f->mon_user[q], f);
		it->mon[q] = m;
		it->mon_name[q] = f->mon_name[q];
		double old = f->mon_hist[(size_t)((f->iter + 1) % (W + 1)) *
		                                 FC_FLOW_MAX_MONITORS + q];
		f->mon_hist[(size_t)slot * FC_FLOW_MAX_MONITORS + q] = m;
		/* built-in monitors are measured against a floor (a fraction
		 * of the dynamic pressure, of the kinetic energy scale), so that
		 * a quantity that is zero up to round-off counts as steady */
		double fl = q == 0 ? 1e-3 * f->o.rho * f->uref * f->uref :
		            q == 1 ? 0.5e-3 * f->uref * f->uref : 0.0;
		double sc = fmax(fmax(fmax(fabs(m), fabs(old)), fl), 1e-300);
		double d = fabs(m - old) / sc;
		if (fabs(m) < 1e-300 && fabs(old) < 1e-300)
			d = 0;
		if (q < 2 && f->o.monitor_user_only)
			d = 0;
		if (!(d <= it->dmon))
			it->dmon = d;
	}
	it->wall_s = fc_time_now() - t0;
	for (int c = 0; c < 4; c++)
		if (!isfinite(it->res[c]))
			return FC_FAIL(FC_ERR_DIVERGED,
			               "flow diverged at iteration %d: the %s "
			               "residual is not a number", f->iter,
			               c == 3 ? "continuity" : c == 0 ? "u" :
			               c == 1 ? "v" : "w");
	return FC_OK;
}

/* ------------------------------------------------------------------ output helpers */

static fc_status out_path(const fc_flow *f, const char *name, char *path,
                          size_t n)
{
	return fc_path_join(path, n, f->out_dir, name);
}

static FILE *open_tsv(fc_flow *f, fc_status *st)
{
	char path[4096];
	*st = out_path(f, "residuals.tsv", path, sizeof path);
	if (*st != FC_OK)
		return NULL;
	int fresh = !fc_path_exists(path);
	FILE *fp = fopen(path, "a");
	if (!fp) {
		*st = FC_FAIL(FC_ERR_IO, "%s: cannot open for appending", path);
		return NULL;
	}
	if (fresh) {
		fprintf(fp, "iter\tres_u\tres_v\tres_w\tres_mass");
		for (int q = 0; q < f->nmon; q++)
			fprintf(fp, "\t%s", f->mon_name[q]);
		fprintf(fp, "\tdmon\tp_iter\tp_res\twall_s\n");
	}
	return fp;
}

static void tsv_line(FILE *fp, const fc_flow_iter *it, double wall)
{
	fprintf(fp, "%d\t%.6e\t%.6e\t%.6e\t%.6e", it->iter, it->res[0],
	        it->res[1], it->res[2], it->res[3]);
	for (int q = 0; q < it->nmon; q++)
		fprintf(fp, "\t%.10g", it->mon[q]);
	fprintf(fp, "\t%.3e\t%d\t%.3e\t%.3f\n", it->dmon, it->p_iter,
	        it->p_res, wall);
}

static fc_status write_outputs(fc_flow *f, const char *vtk_base,
                               const char *state_name)
{
	double t0 = fc_time_now();
	char path[4096];
	if (vtk_base)
		FC_TRY(fc_flow_write_vtk(f, f->out_dir, vtk_base));
	if (state_name) {
		FC_TRY(out_path(f, state_name, path, sizeof path));
		FC_TRY(fc_flow_write_state(f, path));
	}
	f->tm.output += fc_time_now() - t0;
	return FC_OK;
}

/* ------------------------------------------------------------------ the run loop */

fc_status fc_flow_solve(fc_flow *f, fc_flow_stats *st)
{
	const fc_grid *g = f->g;
	memset(st, 0, sizeof *st);
	fc_flow_timers tm0 = f->tm;
	double t0 = fc_time_now();
	int root = g->rank == 0;
	int files = f->o.out_dir && f->o.out_dir[0];
	fc_status s = FC_OK;
	FILE *tsv = NULL;
	if (files) {
		FC_TRY(fc_mkdir_p(f->out_dir));
		if (root)
			tsv = open_tsv(f, &s);
		if (fc_grid_any(g, s != FC_OK)) {
			if (tsv)
				fclose(tsv);
			return s != FC_OK ? s :
			       FC_FAIL(FC_ERR_IO, "flow: rank 0 could not open "
			                          "residuals.tsv");
		}
	}
	fc_progress pr;
	int show = f->o.progress && root;
	int start = f->iter;
	if (show)
		fc_progress_begin(&pr, "flow", f->o.max_iter - start, "it");
	double logr[64];
	int nlog = 0;
	const char *stop = "iteration cap";
	fc_flow_iter it;
	memset(&it, 0, sizeof it);
	while (f->iter < f->o.max_iter) {
		s = fc_flow_iterate(f, &it);
		if (s == FC_ERR_DIVERGED)
			break;
		if (s != FC_OK)
			goto done;
		st->iterations++;
		if (!(it.p_res <= f->o.p_rtol))
			st->p_unconverged++;
		if (tsv)
			tsv_line(tsv, &it, fc_time_now() - t0);
		memcpy(st->res, it.res, sizeof st->res);
		double rmax = fmax(fmax(it.res[0], it.res[1]),
		                   fmax(it.res[2], it.res[3]));
		if (st->iterations > 10 && rmax > 1e-3 && rmax > 1e4 * f->min_res) {
			s = FC_FAIL(FC_ERR_DIVERGED,
			            "flow diverged at iteration %d: the largest "
			            "residual grew to %.3g, %.3g times its minimum",
			            f->iter, rmax, rmax / f->min_res);
			break;
		}
		if (st->iterations > 3)
			f->min_res = fmin(f->min_res, rmax);
		for (int k = 0; k < f->nhooks; k++)
			if (f->hooks[k].iteration)
				FC_TRY_GOTO(s, f->hooks[k].iteration(f->hooks[k].user,
				                                     f, &it),
				            done);
		int window_full = st->iterations > f->o.monitor_window ||
		                  f->iter - start > f->o.monitor_window;
		int conv = rmax <= f->o.tol &&
		           (f->nmon == 0 ||
		            (window_full && it.dmon <= f->o.monitor_tol));
		if (files && f->o.write_every > 0 &&
		    f->iter % f->o.write_every == 0 && !conv)
			FC_TRY_GOTO(s, write_outputs(f, "flow", NULL), done);
		if (files && f->o.restart_every > 0 &&
		    f->iter % f->o.restart_every == 0 && !conv)
			FC_TRY_GOTO(s, write_outputs(f, NULL, "state.fcs"), done);
		if (show) {
			/* ETA from the recent decay rate of the largest residual */
			logr[nlog % 64] = log(fmax(rmax, 1e-300));
			nlog++;
			double total = f->o.max_iter - start;
			if (nlog > 20 && f->o.tol > 0) {
				int back = nlog < 64 ? nlog - 1 : 63;
				double rate = (logr[(nlog - 1) % 64] -
				               logr[(nlog - 1 - back) % 64]) / back;
				if (rate < 0) {
					double left = (log(f->o.tol) -
					               logr[(nlog - 1) % 64]) / rate;
					double est = st->iterations + fmax(left, 1.0);
					if (est < total)
						total = est;
				}
			}
			pr.total = total;
			char extra[160];
			snprintf(extra, sizeof extra,
			         "res u %.2e v %.2e w %.2e mass %.2e | dp %.4g Pa",
			         it.res[0], it.res[1], it.res[2], it.res[3],
			         it.nmon ? it.mon[0] : 0.0);
			fc_progress_update(&pr, st->iterations, extra);
		}
		if (fc_grid_any(g, fc_interrupt_requested())) {
			stop = "interrupted";
			s = FC_FAIL(FC_ERR_INTERRUPTED,
			            "flow interrupted at iteration %d", f->iter);
			break;
		}
		if (conv) {
			st->converged = 1;
			stop = "converged";
			break;
		}
	}
	if (s == FC_ERR_DIVERGED) {
		stop = "diverged";
		char msg[1024];
		snprintf(msg, sizeof msg, "%s", fc_error_message());
		if (files) {
			fc_status w = write_outputs(f, "flow-diverged",
			                            "state-diverged.fcs");
			if (w == FC_OK)
				s = FC_FAIL(FC_ERR_DIVERGED,
				            "%s; its last state is in %s/"
				            "state-diverged.fcs and flow-diverged.*, "
				            "the last good checkpoint in state.fcs",
				            msg, f->out_dir);
			else
				s = FC_FAIL(FC_ERR_DIVERGED, "%s", msg);
		}
	} else if (files) {
		fc_status w = write_outputs(f, "flow", "state.fcs");
		if (s == FC_OK)
			s = w;
	}
done:
	if (show) {
		char extra[128];
		snprintf(extra, sizeof extra, "%s after %d iterations", stop,
		         f->iter);
		fc_progress_end(&pr, extra);
	}
	if (tsv)
		fclose(tsv);
	st->total_iter = f->iter;
	st->wall_s = fc_time_now() - t0;
	double cells = fc_grid_global_cells(g);
	if (st->iterations > 0)
		st->us_per_cell_iter = st->wall_s * 1e6 / (cells * st->iterations);
	st->t_massemble = f->tm.massemble - tm0.massemble;
	st->t_msolve = f->tm.msolve - tm0.msolve;
	st->t_passemble = f->tm.passemble - tm0.passemble;
	st->t_psolve = f->tm.psolve - tm0.psolve;
	st->t_output = f->tm.output - tm0.output;
	st->bytes_massemble = f->tm.bytes_massemble - tm0.bytes_massemble;
	st->bytes_msolve = f->tm.bytes_msolve - tm0.bytes_msolve;
	st->bytes_passemble = f->tm.bytes_passemble - tm0.bytes_passemble;
	return s;
}

/* ------------------------------------------------------------------ derived quantities */

double fc_flow_side_pressure(fc_flow *f, int a, int s)
{
	const fc_grid *g = f->g;
	double v[2] = {0, 0};
	if (g->phys[a][s]) {
		int ta = a == 0 ? 1 : 0, tb = a == 2 ? 1 : 2;
		const long st[3] = {1, g->sx, (long)g->sx * g->sy};
		int in0 = s == 0 ? 0 : g->n[a] - 1;
		long out = s == 0 ? -st[a] : st[a];
		for (int q = 0; q < g->n[tb]; q++)
			for (int r = 0; r < g->n[ta]; r++) {
				int id[3];
				id[a] = in0;
				id[ta] = r;
				id[tb] = q;
				long P = (long)FC_IDX_RAW(g, id[0], id[1], id[2]);
				if (f->solid && f->solid[P])
					continue;
				double A = g->dx[ta][r] * g->dx[tb][q];
				v[0] += 0.5 * (f->p[P] + f->p[P + out]) * A;
				v[1] += A;
			}
	}
	fc_grid_sum(g, v, 2);
	return v[1] > 0 ? v[0] / v[1] : 0.0;
}

/* The net outward volume flux through side (a, s) and the inward part
 * of it, v[0] and v[1] (collective). */
static void side_fluxes(fc_flow *f, int a, int s, double v[2])
{
	const fc_grid *g = f->g;
	v[0] = v[1] = 0;
	if (g->phys[a][s]) {
		int ta = a == 0 ? 1 : 0, tb = a == 2 ? 1 : 2;
		int fb = s == 0 ? 0 : g->n[a];
		for (int q = 0; q < g->n[tb]; q++)
			for (int r = 0; r < g->n[ta]; r++) {
				int id[3];
				id[a] = fb;
				id[ta] = r;
				id[tb] = q;
				long P = (long)FC_IDX_RAW(g, id[0], id[1], id[2]);
				double A = g->dx[ta][r] * g->dx[tb][q];
				double out = (s == 0 ? -1 : 1) * f->u[a][P] * A;
				v[0] += out;
				if (out < 0)
					v[1] -= out;
			}
	}
	fc_grid_sum(g, v, 2);
}

double fc_flow_side_flux(fc_flow *f, int a, int s)
{
	double v[2];
	side_fluxes(f, a, s, v);
	return v[0];
}

double fc_flow_side_inflow(fc_flow *f, int a, int s, double *net)
{
	double v[2];
	side_fluxes(f, a, s, v);
	if (net)
		*net = v[0];
	return v[1];
}

double fc_flow_probe(fc_flow *f, int c, const double x[3])
{
	const fc_grid *g = f->g;
	const double *v = c < 3 ? f->u[c] : f->p;
	double acc[2] = {0, 0};
	int own = 1;
	int i0[3];
	double w[3];
	for (int a = 0; a < 3 && own; a++) {
		const double *xn = g->x[a];
		int n = g->n[a];
		int top = g->phys[a][1];
		if (!(x[a] >= xn[0] && (x[a] < xn[n] || (top && x[a] <= xn[n])))) {
			own = 0;
			break;
		}
		/* node positions of this location along a */
		int face = c == a;
		int lo = -1, hi = n; /* search nodes lo .. hi */
		int i = lo;
		for (int q = lo; q < hi; q++) {
			double xq = face ? xn[q] : g->xc[a][q];
			double xq1 = face ? xn[q + 1] : g->xc[a][q + 1];
			if (x[a] >= xq && x[a] <= xq1) {
				i = q;
				break;
			}
		}
		double xa = face ? xn[i] : g->xc[a][i];
		double xb = face ? xn[i + 1] : g->xc[a][i + 1];
		i0[a] = i;
		w[a] = (x[a] - xa) / (xb - xa);
	}
	if (own) {
		double s = 0;
		for (int q = 0; q < 8; q++) {
			int di = q & 1, dj = (q >> 1) & 1, dk = (q >> 2) & 1;
			double wt = (di ? w[0] : 1 - w[0]) * (dj ? w[1] : 1 - w[1]) *
			            (dk ? w[2] : 1 - w[2]);
			s += wt * v[FC_IDX_RAW(g, i0[0] + di, i0[1] + dj,
			                       i0[2] + dk)];
		}
		acc[0] = s;
		acc[1] = 1;
	}
	fc_grid_sum(g, acc, 2);
	return acc[1] > 0 ? acc[0] / acc[1] : (double)NAN;
}
