/* Tables, figures and the report paragraph of a cooling run. */
#include "cool/cool_impl.h"

#include <math.h>
#include <string.h>

#include "fruitcool/post.h"

static fc_status open_in(fc_file *f, const char *dir, const char *name)
{
	char path[4096];
	FC_TRY(fc_path_join(path, sizeof path, dir, name));
	FC_TRY(fc_file_open(f, path, 0));
	return FC_OK;
}

fc_status fc_cool_write_csv(const fc_cool_result *r, const char *dir)
{
	FC_CHECK(r && dir, FC_ERR_ARG, "fc_cool_write_csv: bad arguments");
	FC_TRY(fc_mkdir_p(dir));
	fc_file f;
	FC_TRY(open_in(&f, dir, "cooling_fruit.csv"));
	fprintf(f.fp, "id,volume_m3,area_m2,mass_kg,h_mean_W_m2K,biot,"
	              "t_half_s,t_78_s,t_half_core_s,t_78_core_s,t_half_mean_s,"
	              "t_78_mean_s,moisture_loss_kg,heat_removed_J,"
	              "heat_surface_J,balance_error,t_core_end_C,t_mean_end_C,"
	              "air_end_C\n");
	for (int i = 0; i < r->n; i++) {
		const fc_cool_fruit_result *p = &r->fruit[i];
		fprintf(f.fp,
		        "%d,%.6e,%.6e,%.6e,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,"
		        "%.6g,%.6e,%.6e,%.6e,%.3e,%.6g,%.6g,%.6g\n",
		        p->id, p->volume, p->area, p->mass, p->h_mean, p->biot,
		        p->t_half, p->t_78, p->t_half_core, p->t_78_core,
		        p->t_half_mean, p->t_78_mean, p->moisture_loss,
		        p->heat_removed, p->heat_surface, p->balance_error,
		        p->t_core_end, p->t_mean_end, p->air_end);
	}
	FC_TRY(fc_file_commit(&f));
	FC_TRY(open_in(&f, dir, "cooling_history.csv"));
	fprintf(f.fp, "time_s");
	for (int i = 0; i < r->n; i++)
		fprintf(f.fp, ",core_%d,mean_%d", r->fruit[i].id, r->fruit[i].id);
	fprintf(f.fp, "\n");
	for (int j = 0; j < r->nt; j++) {
		fprintf(f.fp, "%.6g", r->time[j]);
		for (int i = 0; i < r->n; i++)
			fprintf(f.fp, ",%.5f,%.5f", r->t_core[(size_t)i * r->nt + j],
			        r->t_mean[(size_t)i * r->nt + j]);
		fprintf(f.fp, "\n");
	}
	FC_TRY(fc_file_commit(&f));
	FC_TRY(open_in(&f, dir, "cooling_summary.csv"));
	fprintf(f.fp, "quantity,value,unit\n");
	fprintf(f.fp, "fruit,%d,-\n", r->n);
	fprintf(f.fp, "model,%s,-\n",
	        r->opts.model == FC_COOL_VOXEL ? "voxel" : "radial");
	fprintf(f.fp, "basis,%s,-\n",
	        r->opts.basis == FC_COOL_BASIS_MEAN ? "mean" : "core");
	fprintf(f.fp, "all_reached_78,%d,-\n", r->reached);
	fprintf(f.fp, "t78_box,%.6g,s\n", r->t78_max);
	fprintf(f.fp, "t78_min,%.6g,s\n", r->t78_min);
	fprintf(f.fp, "t78_mean,%.6g,s\n", r->t78_mean);
	fprintf(f.fp, "t78_cv,%.6g,-\n", r->t78_cv);
	fprintf(f.fp, "t78_spread,%.6g,-\n", r->t78_spread);
	fprintf(f.fp, "thalf_mean,%.6g,s\n", r->thalf_mean);
	fprintf(f.fp, "thalf_cv,%.6g,-\n", r->thalf_cv);
	fprintf(f.fp, "moisture_total,%.6e,kg\n", r->moisture_total);
	fprintf(f.fp, "balance_error_max,%.3e,-\n", r->balance_error_max);
	fprintf(f.fp, "balance_error_total,%.3e,-\n", r->balance_error_total);
	fprintf(f.fp, "steps,%d,-\n", r->steps);
	fprintf(f.fp, "t_end,%.6g,s\n", r->t_end);
	fprintf(f.fp, "wall,%.3f,s\n", r->wall_s);
	FC_TRY(fc_file_commit(&f));
	return FC_OK;
}

/* Index of the fruit at rank q (0 fastest, n-1 slowest) by t_78. */
static int by_rank(const fc_cool_result *r, int q)
{
	int best = -1;
	for (int i = 0; i < r->n; i++) {
		double ti = r->fruit[i].t_78;
		if (isnan(ti))
			ti = INFINITY;
		int below = 0;
		for (int j = 0; j < r->n; j++) {
			double tj = r->fruit[j].t_78;
			if (isnan(tj))
				tj = INFINITY;
			below += tj < ti || (!(tj > ti) && !(tj < ti) && j < i);
		}
		if (below == q)
			best = i;
	}
	return best < 0 ? 0 : best;
}

fc_status fc_cool_figures(const fc_cool_result *r, const char *dir)
{
	FC_CHECK(r && dir && r->nt > 0, FC_ERR_ARG,
	         "fc_cool_figures: bad arguments");
	FC_TRY(fc_mkdir_p(dir));
	int nt = r->nt, n = r->n;
	fc_status st = FC_OK;
	double *th = fc_malloc((size_t)nt, sizeof *th);
	double *y = fc_malloc((size_t)nt * 7, sizeof *y);
	double *v = fc_malloc((size_t)n * 2, sizeof *v);
	double *hx = fc_malloc(2 * 21, sizeof *hx);
	double *hy = fc_malloc(2 * 21, sizeof *hy);
	FC_CHECK_GOTO(st, th && y && v && hx && hy, FC_ERR_NOMEM, out,
	              "out of memory (figures)");
	for (int j = 0; j < nt; j++) {
		th[j] = r->time[j] / 3600.0;
		double s = 0, m = 0;
		for (int i = 0; i < n; i++) {
			s += r->fruit[i].mass * r->t_mean[(size_t)i * nt + j];
			m += r->fruit[i].mass;
		}
		y[6 * nt + j] = s / m;
	}
	int pick[3] = {by_rank(r, 0), by_rank(r, n / 2), by_rank(r, n - 1)};
	static const char *lab[6] = {"fastest, core", "fastest, mean",
	                             "median, core", "median, mean",
	                             "slowest, core", "slowest, mean"};
	fc_fig_series s[7];
	for (int q = 0; q < 3; q++) {
		const double *c = r->t_core + (size_t)pick[q] * nt;
		const double *mm = r->t_mean + (size_t)pick[q] * nt;
		memcpy(y + (size_t)(2 * q) * nt, c, (size_t)nt * sizeof *y);
		memcpy(y + (size_t)(2 * q + 1) * nt, mm, (size_t)nt * sizeof *y);
	}
	for (int q = 0; q < 6; q++)
		s[q] = (fc_fig_series){nt, th, y + (size_t)q * nt, lab[q], 0};
	s[6] = (fc_fig_series){nt, th, y + (size_t)6 * nt, "box, mass average", 0};
	char base[4096];
	fc_fig_opts fo = {0};
	fo.title = "Fruit temperatures during cooling";
	fo.xlabel = "time [h]";
	fo.ylabel = "temperature [degC]";
	FC_TRY_GOTO(st, fc_path_join(base, sizeof base, dir, "cooling_histories"),
	            out);
	FC_TRY_GOTO(st, fc_fig_lines(base, &fo, s, 7), out);
	/* histogram of the cooling times [h] */
	int m7 = 0, mh = 0;
	double lo = 1e300, hi = 0;
	for (int i = 0; i < n; i++) {
		double a = r->fruit[i].t_78, b = r->fruit[i].t_half;
		if (!isnan(a)) {
			v[m7++] = a / 3600;
			lo = fmin(lo, a / 3600);
			hi = fmax(hi, a / 3600);
		}
		if (!isnan(b)) {
			v[n + mh++] = b / 3600;
			lo = fmin(lo, b / 3600);
			hi = fmax(hi, b / 3600);
		}
	}
	FC_CHECK_GOTO(st, m7 + mh > 0, FC_ERR_ARG, out,
	              "fc_cool_figures: no fruit reached its half cooling time");
	if (!(hi > lo)) {
		lo *= 0.9;
		hi = hi * 1.1 + 1e-9;
	}
	double pad = 0.05 * (hi - lo);
	lo -= pad;
	hi += pad;
	fc_histogram(v, NULL, m7, lo, hi, 20, hx, hy);
	fc_histogram(v + n, NULL, mh, lo, hi, 20, hx + 21, hy + 21);
	fc_fig_series hs[2] = {{21, hx, hy, "7/8 cooling time", 2},
	                       {21, hx + 21, hy + 21, "half cooling time", 2}};
	fo.title = "Cooling times of the fruit";
	fo.xlabel = "time [h]";
	fo.ylabel = "fraction of fruit";
	FC_TRY_GOTO(st, fc_path_join(base, sizeof base, dir, "cooling_times"),
	            out);
	FC_TRY_GOTO(st, fc_fig_lines(base, &fo, hs, 2), out);
out:
	fc_free(th);
	fc_free(y);
	fc_free(v);
	fc_free(hx);
	fc_free(hy);
	return st;
}

void fc_cool_summary(const fc_cool_result *r, char *buf, size_t n)
{
	if (!buf || n == 0)
		return;
	if (!r) {
		buf[0] = 0;
		return;
	}
	double mass = 0;
	for (int i = 0; i < r->n; i++)
		mass += r->fruit[i].mass;
	snprintf(buf, n,
	         "%d fruit cooled from %.1f to %.1f degC (%s model, %s air, "
	         "cooling times on the %s temperature). Seven-eighths cooling time of "
	         "the box (slowest fruit): %.2f h; mean %.2f h, coefficient of "
	         "variation %.1f %%, (max - min)/mean %.1f %%; half cooling "
	         "time: mean %.2f h. %s Moisture loss over the run: %.2f g in "
	         "all (%.3f %% of the fruit mass). Heat balance: largest "
	         "relative error per fruit %.2e.",
	         r->n, r->t_initial, r->t_air,
	         r->opts.model == FC_COOL_VOXEL ? "voxel" : "radial",
	         r->opts.air == FC_COOL_AIR_CONJUGATE ?
	                 "conjugate (solved every step)" :
	                 (r->opts.air == FC_COOL_AIR_BALANCE ? "slab-balance" :
	                                                        "inlet"),
	         r->opts.basis == FC_COOL_BASIS_MEAN ? "mass-average" : "core",
	         r->t78_max / 3600, r->t78_mean / 3600, 100 * r->t78_cv,
	         100 * r->t78_spread, r->thalf_mean / 3600,
	         r->reached ? "Every fruit reached 7/8."
	                    : "Not every fruit reached 7/8 before t_max.",
	         1e3 * r->moisture_total,
	         100 * r->moisture_total / fmax(1e-30, mass),
	         r->balance_error_max);
}
