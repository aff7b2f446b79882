/* The report stage of a study: results.csv, Table 1 beside the seed's,
 * figures, report.md and report.html. */
#include "study/study_impl.h"

#include "fruitcool/heat.h"
#include "fruitcool/post.h"

#include <errno.h>
#include <stdarg.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

/* ---------------------------------------------------------------- the reference table */

typedef struct ref_row {
	double rate;
	char geometry[32];
	double dp_box, dp_fruit, h_avg;
} ref_row;

/* Read a table with the columns of paper-table1.csv (any order, '#'
 * comments, a header line naming them). */
static fc_status read_reference(const char *path, ref_row **rows, int *n)
{
	*rows = NULL;
	*n = 0;
	FILE *fp = fopen(path, "r");
	FC_CHECK(fp, FC_ERR_IO, "%s: %s", path, strerror(errno));
	char line[1024];
	int ln = 0, col[5] = {-1, -1, -1, -1, -1}, have_head = 0, cap = 0;
	const char *names[5] = {"airflow_l_per_kg_s", "geometry", "dp_box_Pa",
	                        "dp_fruit_Pa", "h_avg_W_m2K"};
	fc_status st = FC_OK;
	while (fgets(line, sizeof line, fp)) {
		ln++;
		char *c = line;
		if (c[0] == '#') {
			/* the header may be a comment line naming the columns */
			if (!have_head && strstr(c, names[0]))
				c += strspn(c, "# \t");
			else
				continue;
		}
		line[strcspn(line, "\r\n")] = '\0';
		if (!*c)
			continue;
		char *cell[16];
		int nc = 0;
		for (char *t = strtok(c, ","); t && nc < 16; t = strtok(NULL, ","))
			cell[nc++] = t;
		if (!have_head) {
			for (int q = 0; q < nc; q++)
				for (int k = 0; k < 5; k++)
					if (!strcmp(cell[q], names[k]))
						col[k] = q;
			for (int k = 0; k < 5; k++)
				if (col[k] < 0) {
					st = FC_FAIL(FC_ERR_PARSE,
					             "%s:%d: the header has no column %s", path,
					             ln, names[k]);
					goto done;
				}
			have_head = 1;
			continue;
		}
		if (*n == cap) {
			cap = cap ? 2 * cap : 8;
			ref_row *r2 = fc_realloc(*rows, (size_t)cap, sizeof **rows);
			if (!r2) {
				st = FC_FAIL(FC_ERR_NOMEM, "out of memory");
				goto done;
			}
			*rows = r2;
		}
		ref_row *r = &(*rows)[*n];
		double v[5];
		for (int k = 0; k < 5; k++) {
			if (col[k] >= nc) {
				st = FC_FAIL(FC_ERR_PARSE, "%s:%d: too few columns", path, ln);
				goto done;
			}
			if (k == 1)
				continue;
			if (fc_parse_double(cell[col[k]], &v[k])) {
				st = FC_FAIL(FC_ERR_PARSE, "%s:%d: %s '%s' is not a number",
				             path, ln, names[k], cell[col[k]]);
				goto done;
			}
		}
		r->rate = v[0];
		snprintf(r->geometry, sizeof r->geometry, "%s", cell[col[1]]);
		r->dp_box = v[2];
		r->dp_fruit = v[3];
		r->h_avg = v[4];
		(*n)++;
	}
	if (!have_head)
		st = FC_FAIL(FC_ERR_PARSE, "%s: no header line", path);
done:
	fclose(fp);
	if (st != FC_OK) {
		fc_free(*rows);
		*rows = NULL;
		*n = 0;
	}
	return st;
}

static const ref_row *find_ref(const ref_row *rows, int n, double rate,
                               const char *geometry)
{
	for (int q = 0; q < n; q++)
		if (fabs(rows[q].rate - rate) < 1e-9 &&
		    !strcmp(rows[q].geometry, geometry))
			return &rows[q];
	return NULL;
}

/* ---------------------------------------------------------------- helpers */

/* A small pool of strings for report tables. */
typedef struct strpool {
	char (*s)[48];
	int n, cap;
} strpool;

static const char *pool_add(strpool *sp, const char *fmt, ...) FC_PRINTF(2, 3);
static const char *pool_add(strpool *sp, const char *fmt, ...)
{
	if (sp->n == sp->cap) {
		int cap = sp->cap ? 2 * sp->cap : 256;
		void *s2 = fc_realloc(sp->s, (size_t)cap, sizeof *sp->s);
		if (!s2)
			return "?";
		sp->s = s2;
		sp->cap = cap;
	}
	va_list ap;
	va_start(ap, fmt);
	vsnprintf(sp->s[sp->n], sizeof sp->s[0], fmt, ap);
	va_end(ap);
	return sp->s[sp->n++];
}

/* Read a whitespace table of numbers (lines starting with a letter or '#'
 * are headers); up to `maxc` columns; returns rows in *v (row-major). */
static fc_status read_columns(const char *path, int maxc, double **v,
                              int *nrow, int *ncol)
{
	*v = NULL;
	*nrow = *ncol = 0;
	FILE *fp = fopen(path, "r");
	FC_CHECK(fp, FC_ERR_IO, "%s: %s", path, strerror(errno));
	char line[4096];
	int cap = 0;
	fc_status st = FC_OK;
	while (fgets(line, sizeof line, fp)) {
		/* a line longer than the buffer: its first columns are here,
		 * the rest is passed over (no second row from its tail) */
		size_t len = strlen(line);
		if (len && line[len - 1] != '\n') {
			int ch;
			while ((ch = fgetc(fp)) != EOF && ch != '\n')
				;
		}
		char *c = line;
		while (*c == ' ' || *c == '\t')
			c++;
		if (!*c || *c == '#' || *c == '\n' ||
		    (*c >= 'a' && *c <= 'z') || (*c >= 'A' && *c <= 'Z'))
			continue;
		double row[32];
		int nc = 0;
		for (char *t = strtok(c, " \t,\r\n"); t && nc < maxc && nc < 32;
		     t = strtok(NULL, " \t,\r\n"))
			if (fc_parse_double(t, &row[nc++]))
				row[nc - 1] = NAN;
		if (*ncol == 0)
			*ncol = nc;
		if (nc < *ncol)
			continue;
		if (*nrow == cap) {
			cap = cap ? 2 * cap : 256;
			double *v2 = fc_realloc(*v, (size_t)cap * (size_t)*ncol,
			                        sizeof **v);
			if (!v2) {
				st = FC_FAIL(FC_ERR_NOMEM, "out of memory");
				break;
			}
			*v = v2;
		}
		memcpy(*v + (size_t)*nrow * *ncol, row, (size_t)*ncol * sizeof *row);
		(*nrow)++;
	}
	fclose(fp);
	return st;
}

/* The run of a geometry at a rate on the study's grid. */
static const fc_study_cfd *find_run(const fc_study *s, const char *g,
                                    double rate, int level)
{
	for (int q = 0; q < s->nrun; q++)
		if (!strcmp(s->run[q].geometry, g) &&
		    fabs(s->run[q].rate - rate) < 1e-9 && s->run[q].level == level &&
		    s->run[q].done)
			return &s->run[q];
	return NULL;
}

static double pct(double a, double b)
{
	return fabs(b) > 0 ? 100 * (a - b) / b : (double)NAN;
}

/* ---------------------------------------------------------------- figures */

static fc_status fig_sections(fc_report *rep, const fc_study_cfd *r,
                              const char *out, const char *label, int ns,
                              const double *fr, double vmax)
{
	for (int q = 0; q < ns; q++) {
		char path[4300], base[4300], png[256], title[160];
		snprintf(path, sizeof path, "%s/section-%d.txt", r->dir, q + 1);
		if (!fc_path_exists(path))
			continue;
		fc_study_map m;
		FC_TRY(fc_study_read_map(path, &m));
		snprintf(png, sizeof png, "figures/section-%s-%g-%d", r->geometry,
		         r->rate, q + 1);
		snprintf(base, sizeof base, "%s/%s", out, png);
		snprintf(title, sizeof title, "%s, %g l/(kg s): x/L = %.2f", label,
		         r->rate, fr[q]);
		fc_fig_opts o = {title, "y [m]", "z [m]", 0, 0, 0, 0, 0, 0, 0};
		fc_status st = fc_fig_map(base, &o, m.nx, m.ny, m.xc, m.yc, m.val, 0,
		                          vmax, "|u| [m/s]");
		fc_study_map_free(&m);
		FC_TRY(st);
		char cap[200];
		snprintf(cap, sizeof cap,
		         "Velocity magnitude across the package at x/L = %.2f (%s, "
		         "%g l/(kg s)); grey: solid.",
		         fr[q], label, r->rate);
		strcat(png, ".png");
		FC_TRY(fc_report_figure(rep, png, cap));
	}
	return FC_OK;
}

/* The two-column file `name` of the fruit and sphere runs at `rate` as
 * line series (x and y halves of one buffer per series, freed by the
 * caller); runs without the file, or with fewer than `minrows` rows, are
 * left out. */
typedef struct xy_set {
	fc_fig_series ser[2];
	double *buf[2];
	char lab[2][64];
	int n;
} xy_set;

static fc_status collect_xy(const fc_study *s, const fc_params *p,
                            double rate, const char *name, int minrows,
                            int style, xy_set *xs)
{
	memset(xs, 0, sizeof *xs);
	const char *geo[2] = {"fruit", "spheres"};
	for (int q = 0; q < 2; q++) {
		const fc_study_cfd *r = find_run(s, geo[q], rate, 0);
		if (!r)
			continue;
		char path[4300];
		snprintf(path, sizeof path, "%s/%s", r->dir, name);
		if (!fc_path_exists(path))
			continue;
		double *v;
		int nr, nc;
		FC_TRY(read_columns(path, 2, &v, &nr, &nc));
		if (nc < 2 || nr < minrows) {
			fc_free(v);
			continue;
		}
		double *xy = fc_malloc((size_t)(2 * nr), sizeof *xy);
		if (!xy) {
			fc_free(v);
			return FC_FAIL(FC_ERR_NOMEM, "out of memory");
		}
		for (int k = 0; k < nr; k++) {
			xy[k] = v[2 * k];
			xy[nr + k] = v[2 * k + 1];
		}
		fc_free(v);
		int i = xs->n++;
		xs->buf[i] = xy;
		snprintf(xs->lab[i], sizeof xs->lab[i], "%s", fc_study_label(p, geo[q]));
		xs->ser[i] = (fc_fig_series){nr, xy, xy + nr, xs->lab[i], style};
	}
	return FC_OK;
}

static void xy_free(xy_set *xs)
{
	for (int q = 0; q < 2; q++)
		fc_free(xs->buf[q]);
}

static fc_status fig_hist(fc_report *rep, const fc_study *s,
                          const fc_params *p, const char *out, double rate)
{
	xy_set xs;
	fc_status st = collect_xy(s, p, rate, "h-hist.tsv", 2, 2, &xs);
	if (st != FC_OK) {
		xy_free(&xs);
		return st;
	}
	fc_fig_series *ser = xs.ser;
	int ns = xs.n;
	if (ns > 0) {
		char base[4300], title[96];
		snprintf(base, sizeof base, "%s/figures/h-distribution-%g", out, rate);
		snprintf(title, sizeof title,
		         "Surface heat-transfer coefficient, %g l/(kg s)", rate);
		fc_fig_opts o = {title, "h / h_avg", "relative frequency (area)", 0,
		                 0, 0, 0, 0, 0, 0};
		st = fc_fig_lines(base, &o, ser, ns);
		if (st == FC_OK) {
			char png[128], cap[200];
			snprintf(png, sizeof png, "figures/h-distribution-%g.png", rate);
			snprintf(cap, sizeof cap,
			         "Relative frequency of h normalised by its area average "
			         "(the seed's Figure 5), %g l/(kg s).",
			         rate);
			st = fc_report_figure(rep, png, cap);
		}
	}
	xy_free(&xs);
	return st;
}

static fc_status fig_per_fruit(fc_report *rep, const fc_study *s,
                               const fc_params *p, const char *out,
                               double rate)
{
	xy_set xs;
	fc_status st = collect_xy(s, p, rate, "fruit-h.tsv", 1, 1, &xs);
	fc_fig_series *ser = xs.ser;
	int ns = st == FC_OK ? xs.n : 0;
	if (ns > 0) {
		char base[4300], title[96];
		snprintf(base, sizeof base, "%s/figures/h-per-fruit-%g", out, rate);
		snprintf(title, sizeof title, "Mean h of each fruit, %g l/(kg s)",
		         rate);
		fc_fig_opts o = {title, "fruit (in order of distance from the inlet)",
		                 "h [W/(m2 K)]", 0, 0, 0, 0, 0, 0, 0};
		FC_TRY_GOTO(st, fc_fig_lines(base, &o, ser, ns), done);
		char png[128];
		snprintf(png, sizeof png, "figures/h-per-fruit-%g.png", rate);
		FC_TRY_GOTO(st,
		            fc_report_figure(rep, png,
		                             "Area-averaged h of every fruit, fruit "
		                             "sorted by the x of their centre."),
		            done);
	}
done:
	xy_free(&xs);
	return st;
}

/* The first `maxc` columns of a run's table `name` (residuals.tsv,
 * h-checks.tsv); none (*nrow = 0) where the run has no such file. */
static fc_status read_run_table(const fc_study_cfd *r, const char *name,
                                int maxc, double **v, int *nrow, int *ncol)
{
	char path[4300];
	snprintf(path, sizeof path, "%s/%s", r->dir, name);
	*v = NULL;
	*nrow = *ncol = 0;
	if (!fc_path_exists(path))
		return FC_OK;
	return read_columns(path, maxc, v, nrow, ncol);
}

/* A convergence history of a run against the iteration, on a logarithmic
 * axis, as figures/STEM-GEOMETRY-RATE and a figure of the report; `what`
 * heads the title, the caption is `cap`. */
static fc_status fig_history(fc_report *rep, const fc_study_cfd *r,
                             const fc_params *p, const char *out,
                             const char *stem, const char *what,
                             const char *ylabel, const fc_fig_series *ser,
                             int ns, const char *cap)
{
	char base[4300], title[160], png[160];
	snprintf(png, sizeof png, "figures/%s-%s-%g", stem, r->geometry, r->rate);
	snprintf(base, sizeof base, "%s/%s", out, png);
	snprintf(title, sizeof title, "%s, %s, %g l/(kg s)", what,
	         fc_study_label(p, r->geometry), r->rate);
	fc_fig_opts o = {title, "iteration", ylabel, 1, 0, 0, 0, 0, 0, 0};
	FC_TRY(fc_fig_lines(base, &o, ser, ns));
	strcat(png, ".png");
	return fc_report_figure(rep, png, cap);
}

static fc_status fig_residuals(fc_report *rep, const fc_study_cfd *r,
                               const fc_params *p, const char *out)
{
	double *v;
	int nr, nc;
	FC_TRY(read_run_table(r, "residuals.tsv", 5, &v, &nr, &nc));
	fc_status st = FC_OK;
	if (nr >= 2 && nc >= 5) {
		double *col = fc_malloc((size_t)(5 * nr), sizeof *col);
		FC_CHECK_GOTO(st, col, FC_ERR_NOMEM, done, "out of memory");
		for (int k = 0; k < nr; k++)
			for (int c = 0; c < 5; c++)
				col[(size_t)c * nr + k] = fmax(v[(size_t)k * nc + c], 1e-16);
		const char *names[4] = {"u", "v", "w", "continuity"};
		fc_fig_series ser[4];
		for (int c = 0; c < 4; c++)
			ser[c] = (fc_fig_series){nr, col, col + (size_t)(c + 1) * nr,
			                         names[c], 0};
		char cap[160];
		snprintf(cap, sizeof cap, "Residual history of the flow solve (%s, "
		                          "%g l/(kg s)).",
		         fc_study_label(p, r->geometry), r->rate);
		st = fig_history(rep, r, p, out, "residuals", "Residuals",
		                 "normalised residual", ser, 4, cap);
		fc_free(col);
	}
done:
	fc_free(v);
	return st;
}

/* The h monitor's checks (h-checks.tsv): the relative change of the mean
 * h, and the largest and RMS change of the fruit's h, against iteration. */
static fc_status fig_h_checks(fc_report *rep, const fc_study_cfd *r,
                              const fc_params *p, const char *out)
{
	double *v;
	int nr, nc;
	FC_TRY(read_run_table(r, "h-checks.tsv", 5, &v, &nr, &nc));
	fc_status st = FC_OK;
	double *col = NULL;
	if (nr < 3 || nc < 5)
		goto done;
	col = fc_malloc((size_t)(4 * nr), sizeof *col);
	FC_CHECK_GOTO(st, col, FC_ERR_NOMEM, done, "out of memory");
	/* the first check has no change; a failed check none either */
	int n = 0;
	for (int k = 0; k < nr; k++) {
		const double *row = v + (size_t)k * nc;
		if (!(row[2] >= 0 && row[3] >= 0 && row[4] >= 0))
			continue;
		col[n] = row[0];
		for (int c = 0; c < 3; c++)
			col[(size_t)(c + 1) * nr + n] = fmax(row[2 + c], 1e-12);
		n++;
	}
	if (n < 2)
		goto done;
	const char *names[3] = {"mean h", "largest of a fruit", "RMS over fruit"};
	fc_fig_series ser[3];
	for (int c = 0; c < 3; c++)
		ser[c] = (fc_fig_series){n, col, col + (size_t)(c + 1) * nr,
		                         names[c], 0};
	char cap[240];
	snprintf(cap, sizeof cap, "The h monitor (%s, %g l/(kg s)): how much the "
	                          "mean h and the fruit's h still moved between "
	                          "two heat solves on the flow, "
	                          "`flow.monitor_window` iterations apart.",
	         fc_study_label(p, r->geometry), r->rate);
	st = fig_history(rep, r, p, out, "h-checks", "Change of h between checks",
	                 "relative change over the window", ser, 3, cap);
done:
	fc_free(col);
	fc_free(v);
	return st;
}

static fc_status fig_surface(fc_report *rep, const fc_study_cfd *r,
                             const fc_params *p)
{
	char png[160], path[4300], cap[200];
	snprintf(png, sizeof png, "figures/h-surface-%s-%g.png", r->geometry,
	         r->rate);
	snprintf(path, sizeof path, "%s/../../%s", r->dir, png);
	if (!fc_path_exists(path))
		return FC_OK;
	snprintf(cap, sizeof cap,
	         "h on the fruit surfaces seen from above the inlet (%s, %g "
	         "l/(kg s); the seed's Figure 4).",
	         fc_study_label(p, r->geometry), r->rate);
	return fc_report_figure(rep, png, cap);
}

/* ---------------------------------------------------------------- the report */

static fc_status write_results_csv(const fc_params *p, const fc_study *s,
                                   const char *out)
{
	char path[4300];
	snprintf(path, sizeof path, "%s/results.csv", out);
	fc_file f;
	FC_TRY(fc_file_open(&f, path, 0));
	fprintf(f.fp,
	        "airflow_l_per_kg_s,geometry,dp_box_Pa,dp_fruit_Pa,h_avg_W_m2K,"
	        "h_cv,h_fruit_min_W_m2K,h_fruit_max_W_m2K,h_limit_W_m2K,"
	        "air_effectiveness,h_lm_W_m2K,bypass_share,"
	        "heat_W,moisture_loss_kg_s,hm_avg_m_s,heat_balance,"
	        "vapour_balance,inlet_velocity_m_s,fruit_mass_kg,fruit_count,"
	        "grid_level,cell_m,cells,iterations,converged,res_max,"
	        "monitor_change,h_checks,h_change,h_fruit_change,wall_s,"
	        "outlet_backflow\n");
	for (int q = 0; q < s->nrun; q++) {
		const fc_study_cfd *r = &s->run[q];
		if (!r->done)
			continue;
		fprintf(f.fp,
		        "%g,%s,%.6g,%.6g,%.6g,%.4g,%.6g,%.6g,%.6g,%.4g,%.6g,%.4g,"
		        "%.6g,%.6g,%.6g,"
		        "%.3g,%.3g,%.6g,%.6g,%.0f,%d,%.6g,%.0f,%.0f,%s,%.3g,%.3g,"
		        "%.0f,%.3g,%.3g,%.1f,%.3g\n",
		        r->rate, fc_study_label(p, r->geometry), r->dp_box, r->dp_fruit,
		        r->h_avg, r->h_cv, r->h_min, r->h_max, r->h_limit,
		        r->air_effectiveness, r->h_lm, r->bypass, r->q_fruit,
		        r->vapour, r->hm_avg, r->balance_heat, r->balance_vapour,
		        r->u_in, r->mass, r->nfruit, r->level, r->cell, r->cells,
		        r->iterations, r->converged > 0 ? "yes" : "no", r->res_max,
		        r->mon_change, r->h_checks, r->h_change, r->h_fruit_change,
		        r->wall_s, r->outlet_backflow);
	}
	return fc_file_commit(&f);
}

/* Fill s->run from the metrics files when the caller gave no study. */
static fc_status load_runs(const fc_params *p, const char *out, fc_study *s);

fc_status fc_study_report(const fc_params *p, const char *out, fc_study *sin)
{
	fc_study local;
	memset(&local, 0, sizeof local);
	fc_study *s = sin;
	if (!s) {
		s = &local;
		FC_TRY(load_runs(p, out, s));
	}
	fc_report *rep = NULL;
	ref_row *ref = NULL;
	int nref = 0;
	strpool pool = {NULL, 0, 0};
	fc_status st = FC_OK;
	char path[4300], title[300];
	snprintf(path, sizeof path, "%s/figures", out);
	FC_TRY_GOTO(st, fc_mkdir_p(path), done);
	FC_TRY_GOTO(st, write_results_csv(p, s, out), done);

	if (p->study.reference[0])
		snprintf(path, sizeof path, "%s", p->study.reference);
	else
		FC_TRY_GOTO(st, fc_data_locate("reference/paper-table1.csv", path,
		                               sizeof path),
		            done);
	FC_TRY_GOTO(st, read_reference(path, &ref, &nref), done);

	snprintf(title, sizeof title, "fruitcool study: %s", p->run.name);
	FC_TRY_GOTO(st, fc_report_create(title, &rep), done);
	int nfruit = 0;
	double mass = 0;
	fc_heat_opts ho;
	FC_TRY_GOTO(st, fc_heat_opts_from_params(p, &ho), done);
	for (int q = 0; q < s->nrun; q++)
		if (s->run[q].done && !strcmp(s->run[q].geometry, "fruit")) {
			nfruit = (int)s->run[q].nfruit;
			mass = s->run[q].mass;
		}
	FC_TRY_GOTO(st,
	            fc_report_text(rep,
	                           "Forced-air cooling of %d %s fruit (%.2f kg) "
	                           "packed by DEM in a `%s` package, and of their "
	                           "volume-equivalent spheres; air at %g °C, fruit "
	                           "at %g °C. Steady RANS (%s%s) with immersed "
	                           "boundaries on a Cartesian grid, cell %.1f mm "
	                           "in the package. Every quantity is defined in "
	                           "`docs/study.md`.",
	                           nfruit, p->shape.model, mass, p->package.preset,
	                           ho.t_in, ho.t_fruit, p->turb.model,
	                           strcmp(p->turb.model, "laminar") &&
	                                           !strcmp(p->turb.transition,
	                                                   "gamma") ?
	                                   ", gamma transition model" :
	                                   "",
	                           1e3 * p->study.cell),
	            done);

	/* Table 1 */
	FC_TRY_GOTO(st, fc_report_text(rep, "## Table 1: pressure drop and heat "
	                                    "transfer, beside the seed paper"),
	            done);
	{
		const char *head[] = {"rate l/(kg s)", "geometry", "Δp box Pa",
		                        "seed", "diff %", "Δp fruit Pa", "seed",
		                        "diff %", "h W/(m² K)", "seed", "diff %"};
		enum { nc = sizeof head / sizeof head[0] };
		const char **cells = fc_calloc((size_t)(nc * s->nrun), sizeof *cells);
		FC_CHECK_GOTO(st, cells, FC_ERR_NOMEM, done, "out of memory");
		int nrow = 0;
		for (int q = 0; q < s->nrun; q++) {
			const fc_study_cfd *r = &s->run[q];
			if (!r->done || r->level != 0)
				continue;
			const char *lab = fc_study_label(p, r->geometry);
			const ref_row *rr = find_ref(ref, nref, r->rate, lab);
			const char **c = cells + nc * nrow++;
			c[0] = pool_add(&pool, "%g", r->rate);
			c[1] = lab;
			c[2] = pool_add(&pool, "%.4g", r->dp_box);
			c[5] = pool_add(&pool, "%.3g", r->dp_fruit);
			c[8] = pool_add(&pool, "%.4g", r->h_avg);
			if (rr) {
				c[3] = pool_add(&pool, "%.4g", rr->dp_box);
				c[4] = pool_add(&pool, "%+.1f", pct(r->dp_box, rr->dp_box));
				c[6] = pool_add(&pool, "%.3g", rr->dp_fruit);
				c[7] = pool_add(&pool, "%+.1f",
				                pct(r->dp_fruit, rr->dp_fruit));
				c[9] = pool_add(&pool, "%.4g", rr->h_avg);
				c[10] = pool_add(&pool, "%+.1f", pct(r->h_avg, rr->h_avg));
			} else {
				c[3] = c[4] = c[6] = c[7] = c[9] = c[10] = "–";
			}
		}
		st = fc_report_table(rep, nc, nrow, head, cells);
		fc_free(cells);
		FC_TRY_GOTO(st, st, done);
	}
	if (!strcasecmp(p->package.preset, "supervent") &&
	    fabs(p->package.vent_scale - 1) < 1e-12 && !p->package.hole[0])
		st = fc_report_text(rep,
		                    "The Supervent's vents are a stated assumption "
		                    "(the carton's are not published; "
		                    "`docs/package.md`) whose slot width was "
		                    "calibrated once: it makes the box pressure drop "
		                    "of the seed's 55 apples at 2 l/(kg s) 141.2 Pa "
		                    "on the seed's resolution (2.2 mm cells). Every "
		                    "other entry is a prediction; on a coarser grid "
		                    "the box pressure drop is not the calibrated "
		                    "one.");
	else
		st = fc_report_text(rep,
		                    "The vents of this package (`%s`, "
		                    "`package.vent_scale` = %g%s) are not the "
		                    "calibrated Supervent's: every entry is a "
		                    "prediction; the box pressure drop scales "
		                    "roughly as the inverse square of the open "
		                    "area.",
		                    p->package.preset, p->package.vent_scale,
		                    p->package.hole[0] ? ", own holes" : "");
	FC_TRY_GOTO(st, st, done);

	/* the first law: with T_ref the inlet temperature no mean h can exceed
	 * rho c_p Q_air / A_fruit; say where the reference's does */
	{
		char over[1024] = "";
		size_t used = 0;
		for (int q = 0; q < s->nrun; q++) {
			const fc_study_cfd *r = &s->run[q];
			if (!r->done || r->level != 0 || !(r->h_limit > 0))
				continue;
			const char *lab = fc_study_label(p, r->geometry);
			const ref_row *rr = find_ref(ref, nref, r->rate, lab);
			if (!rr || rr->h_avg <= r->h_limit || used + 96 > sizeof over)
				continue;
			used += (size_t)snprintf(over + used, sizeof over - used,
			                         "%s%s at %g l/(kg s): %.4g against %.3g",
			                         used ? "; " : "", lab, r->rate,
			                         rr->h_avg, r->h_limit);
		}
		if (used)
			FC_TRY_GOTO(st,
			            fc_report_text(rep,
			                           "**The first law bounds h.** With "
			                           "T_ref the inlet air temperature, "
			                           "no mean h can exceed "
			                           "ρ c_p Q_air / A_fruit, the value at "
			                           "which all the air would leave at "
			                           "the fruit's temperature (column "
			                           "'air heated' below; the bound "
			                           "depends on the fruit's mass over "
			                           "their area, not on their number). "
			                           "The seed's h exceeds it for this "
			                           "packing (W/(m² K)): %s. Its h "
			                           "cannot be a mean on the inlet "
			                           "temperature (`docs/study.md`).",
			                           over),
			            done);
	}

	/* more metrics */
	FC_TRY_GOTO(st, fc_report_text(rep, "## Uniformity, bypass, moisture, "
	                                    "convergence\n\n"
	                                    "'air heated' is the heat from the "
	                                    "fruit over ρ c_p Q_air (T_fruit − "
	                                    "T_in), which is also h over its "
	                                    "first-law limit ρ c_p Q_air / "
	                                    "A_fruit (in brackets, W/(m² K)); "
	                                    "'h log-mean' is the mean h on the "
	                                    "log-mean temperature difference "
	                                    "of air and fruit, h_limit "
	                                    "ln(1 / (1 − ε)); 'h change' the "
	                                    "relative change of the mean h and "
	                                    "the largest of one fruit's h "
	                                    "between the last two h checks, "
	                                    "`study.h_monitor`; 'outlet "
	                                    "backflow' the air that enters "
	                                    "through the outlet over the net "
	                                    "flow through it, large where the "
	                                    "jets leaving the package reach "
	                                    "the outlet (`study.downstream`, "
	                                    "`docs/study.md`)."),
	            done);
	{
		const char *head[] = {"rate", "geometry", "h CV (per fruit)",
		                        "h min..max",
		                        "air heated ε (h limit; h log-mean)",
		                        "bypass", "outlet backflow",
		                        "moisture g/h",
		                        "heat balance", "iterations",
		                        "residual / monitor change",
		                        "h change: mean / largest fruit", "wall s"};
		enum { nc = sizeof head / sizeof head[0] };
		const char **cells = fc_calloc((size_t)(nc * s->nrun), sizeof *cells);
		FC_CHECK_GOTO(st, cells, FC_ERR_NOMEM, done, "out of memory");
		int nrow = 0;
		for (int q = 0; q < s->nrun; q++) {
			const fc_study_cfd *r = &s->run[q];
			if (!r->done)
				continue;
			const char **c = cells + nc * nrow++;
			c[0] = pool_add(&pool, "%g%s", r->rate,
			                r->level ? (r->level == 1 ? " (grid 1)"
			                                          : " (grid 2)")
			                         : "");
			c[1] = fc_study_label(p, r->geometry);
			c[2] = pool_add(&pool, "%.1f %%", 100 * r->h_cv);
			c[3] = pool_add(&pool, "%.3g..%.3g", r->h_min, r->h_max);
			c[4] = pool_add(&pool, "%.1f %% (%.3g; %.3g)",
			                100 * r->air_effectiveness, r->h_limit, r->h_lm);
			c[5] = pool_add(&pool, "%.1f %%", 100 * r->bypass);
			c[6] = isfinite(r->outlet_backflow) ?
			               pool_add(&pool, "%.0f %%",
			                        100 * r->outlet_backflow) :
			               pool_add(&pool, "–");
			c[7] = pool_add(&pool, "%.3g", r->vapour * 3.6e6);
			c[8] = pool_add(&pool, "%.2g", r->balance_heat);
			c[9] = pool_add(&pool, "%.0f%s", r->iterations,
			                r->converged > 0 ? "" : " (not converged)");
			c[10] = pool_add(&pool, "%.1e / %.1e", r->res_max, r->mon_change);
			c[11] = r->h_checks >= 2 ?
			                pool_add(&pool, "%.1e / %.1e", r->h_change,
			                         r->h_fruit_change) :
			                pool_add(&pool, "–");
			c[12] = pool_add(&pool, "%.0f", r->wall_s);
		}
		st = fc_report_table(rep, nc, nrow, head, cells);
		fc_free(cells);
		FC_TRY_GOTO(st, st, done);
	}

	/* cooling */
	if (p->cooling.enabled) {
		int conj = !strcasecmp(p->cooling.air, "conjugate");
		FC_TRY_GOTO(st,
		            fc_report_text(rep,
		                           "## Cooling of every fruit\n\n"
		                           "From %g °C with the flow frozen at its "
		                           "steady state, conduction in each fruit "
		                           "(%s model) driven by %s "
		                           "(`docs/cool.md`). "
		                           "Seven-eighths cooling time of the box = "
		                           "that of its slowest fruit. Energy "
		                           "balance: heat removed from the fruit "
		                           "against the time integral of their "
		                           "surface heat flow%s.",
		                           p->cooling.initial_temperature,
		                           p->cooling.model,
		                           !conj ?
		                                   "the steady h and h_m of every "
		                                   "surface element" :
		                                   "the steady h and h_m of every "
		                                   "surface element, each exchanging "
		                                   "with an air temperature solved "
		                                   "with the air before every step "
		                                   "from the fruits' surface "
		                                   "temperatures (conjugate, "
		                                   "experimental)",
		                           !conj ? "" :
		                                   "; air balance: heat carried off "
		                                   "by the air against the fruits' "
		                                   "convective loss"),
		            done);
		int ncol = conj ? 9 : 8;
		const char *head[9] = {"rate", "geometry", "half time h (mean)",
		                       "7/8 time h (mean)", "7/8 time of the box h",
		                       "7/8 CV", "moisture g", "energy balance",
		                       "air balance"};
		const char **cells = fc_calloc((size_t)(9 * s->nrun), sizeof *cells);
		FC_CHECK_GOTO(st, cells, FC_ERR_NOMEM, done, "out of memory");
		int nrow = 0;
		for (int q = 0; q < s->nrun; q++) {
			const fc_study_cfd *r = &s->run[q];
			if (!r->done || r->level != 0)
				continue;
			const char **c = cells + ncol * nrow++;
			c[0] = pool_add(&pool, "%g", r->rate);
			c[1] = fc_study_label(p, r->geometry);
			c[2] = pool_add(&pool, "%.2f", r->cool_thalf_mean / 3600);
			c[3] = pool_add(&pool, "%.2f", r->cool_t78_mean / 3600);
			c[4] = pool_add(&pool, "%.2f", r->cool_t78_max / 3600);
			c[5] = pool_add(&pool, "%.1f %%", 100 * r->cool_t78_cv);
			c[6] = pool_add(&pool, "%.3g", 1e3 * r->cool_moisture);
			c[7] = pool_add(&pool, "%.1e", r->cool_balance);
			if (conj)
				c[8] = pool_add(&pool, "%+.1e", r->cool_air_balance);
		}
		st = fc_report_table(rep, ncol, nrow, head, cells);
		fc_free(cells);
		FC_TRY_GOTO(st, st, done);
		for (int q = 0; q < s->nrun; q++) {
			const fc_study_cfd *r = &s->run[q];
			if (!r->done || r->level != 0 ||
			    fabs(r->rate - p->study.grid_rate) > 1e-9)
				continue;
			const char *figs[2] = {"cooling_histories", "cooling_times"};
			const char *caps[2] = {"core and mass-average temperature of "
			                       "every fruit",
			                       "distribution of the half and 7/8 "
			                       "cooling times"};
			for (int k = 0; k < 2; k++) {
				char rel[4300], abs_[4400], cap[300];
				const char *b = strstr(r->dir, "/cfd/");
				snprintf(rel, sizeof rel, "%s/cooling/%s.png",
				         b ? b + 1 : r->dir, figs[k]);
				snprintf(abs_, sizeof abs_, "%s/%s", out, rel);
				if (!fc_path_exists(abs_))
					continue;
				snprintf(cap, sizeof cap, "Cooling, %s at %g l/(kg s): %s.",
				         fc_study_label(p, r->geometry), r->rate, caps[k]);
				FC_TRY_GOTO(st, fc_report_figure(rep, rel, cap), done);
			}
		}
	}

	/* grid study */
	if (p->study.grid_levels >= 3) {
		FC_TRY_GOTO(st,
		            fc_report_text(rep,
		                           "## Grid convergence at %g l/(kg s)\n\n"
		                           "Three grids refined by %g; Richardson "
		                           "extrapolation (Roache 1994; Celik et al. "
		                           "2008) of the finest value.",
		                           p->study.grid_rate, p->study.grid_ratio),
		            done);
		const char *head[] = {"geometry", "quantity", "fine", "medium",
		                       "coarse", "order", "extrapolated",
		                       "error %", "GCI %"};
		enum { nc = sizeof head / sizeof head[0] };
		/* two geometries, three quantities each */
		const char **cells = fc_calloc(nc * 6, sizeof *cells);
		FC_CHECK_GOTO(st, cells, FC_ERR_NOMEM, done, "out of memory");
		int nrow = 0;
		const char *geo[2] = {"fruit", "spheres"};
		for (int gq = 0; gq < 2; gq++) {
			const fc_study_cfd *rl[3];
			int ok = 1;
			for (int l = 0; l < 3; l++)
				ok &= (rl[l] = find_run(s, geo[gq], p->study.grid_rate, l)) !=
				      NULL;
			if (!ok)
				continue;
			const char *qn[3] = {"Δp box", "Δp fruit", "h avg"};
			for (int k = 0; k < 3; k++) {
				double fv[3];
				for (int l = 0; l < 3; l++)
					fv[l] = k == 0 ? rl[l]->dp_box
					        : k == 1 ? rl[l]->dp_fruit
					                 : rl[l]->h_avg;
				fc_richardson rc;
				fc_study_richardson(fv, p->study.grid_ratio, &rc);
				const char **c = cells + nc * nrow++;
				c[0] = fc_study_label(p, geo[gq]);
				c[1] = qn[k];
				for (int l = 0; l < 3; l++)
					c[2 + l] = pool_add(&pool, "%.4g", fv[l]);
				c[5] = rc.monotone ? pool_add(&pool, "%.2f", rc.order)
				                   : "not monotone";
				c[6] = pool_add(&pool, "%.4g", rc.extrapolated);
				c[7] = pool_add(&pool, "%.2f", 100 * rc.error);
				c[8] = rc.monotone ? pool_add(&pool, "%.2f", 100 * rc.gci)
				                   : "–";
			}
		}
		st = fc_report_table(rep, nc, nrow, head, cells);
		fc_free(cells);
		FC_TRY_GOTO(st, st, done);
	}

	/* figures at the grid-study rate (or the middle rate) */
	{
		double rates[32];
		int nr = fc_study_parse_list(p->study.rates, rates, 32);
		double rate = nr > 0 ? rates[nr / 2] : 2;
		for (int q = 0; q < nr; q++)
			if (fabs(rates[q] - p->study.grid_rate) < 1e-9)
				rate = rates[q];
		double fr[16];
		int ns = fc_study_parse_list(p->study.sections, fr, 16);
		FC_TRY_GOTO(st,
		            fc_report_text(rep, "## Velocity sections at %g l/(kg s) "
		                                "(the seed's Figure 3)",
		                           rate),
		            done);
		double vmax = 0;
		const char *geo[2] = {"fruit", "spheres"};
		for (int gq = 0; gq < 2; gq++) {
			const fc_study_cfd *r = find_run(s, geo[gq], rate, 0);
			if (r)
				vmax = fmax(vmax, 4 * r->u_in);
		}
		for (int gq = 0; gq < 2; gq++) {
			const fc_study_cfd *r = find_run(s, geo[gq], rate, 0);
			if (r)
				FC_TRY_GOTO(st,
				            fig_sections(rep, r, out, fc_study_label(p, geo[gq]), ns,
				                         fr, vmax),
				            done);
		}
		FC_TRY_GOTO(st, fc_report_text(rep, "## Surface heat transfer"), done);
		for (int gq = 0; gq < 2; gq++) {
			const fc_study_cfd *r = find_run(s, geo[gq], rate, 0);
			if (r)
				FC_TRY_GOTO(st, fig_surface(rep, r, p), done);
		}
		FC_TRY_GOTO(st, fig_hist(rep, s, p, out, rate), done);
		FC_TRY_GOTO(st, fig_per_fruit(rep, s, p, out, rate), done);
		FC_TRY_GOTO(st, fc_report_text(rep, "## Convergence"), done);
		for (int gq = 0; gq < 2; gq++) {
			const fc_study_cfd *r = find_run(s, geo[gq], rate, 0);
			if (r)
				FC_TRY_GOTO(st, fig_residuals(rep, r, p, out), done);
		}
		for (int gq = 0; gq < 2; gq++) {
			const fc_study_cfd *r = find_run(s, geo[gq], rate, 0);
			if (r)
				FC_TRY_GOTO(st, fig_h_checks(rep, r, p, out), done);
		}
	}
	FC_TRY_GOTO(st,
	            fc_report_text(rep,
	                           "## Files\n\n"
	                           "- `results.csv`: every run, Table 1 columns "
	                           "first.\n"
	                           "- `cfd/<scene>-<rate>/flow.vtr`: velocity, "
	                           "pressure, viscosity (and k, omega, mu_t, "
	                           "the intermittency of the turbulence "
	                           "model) for ParaView; "
	                           "`surfaces.vtp`: q and h on every fruit "
	                           "triangle; `fruit.csv`: per-fruit table; "
	                           "`residuals.tsv`: the convergence history; "
	                           "`h-checks.tsv`: the h monitor's checks, "
	                           "each fruit's h among them.\n"
	                           "- `pack/`: the packing (`scene.fcs`, "
	                           "`packing.csv`, `packed.stl`, `packing.vtp`).\n"
	                           "- `run.log`: the log of every run of the "
	                           "study."),
	            done);
	FC_TRY_GOTO(st, fc_report_write(rep, out), done);
done:
	fc_report_destroy(&rep);
	fc_free(ref);
	fc_free(pool.s);
	if (s == &local)
		fc_free(local.run);
	return st;
}

static fc_status load_runs(const fc_params *p, const char *out, fc_study *s)
{
	FC_TRY(fc_study_plan(p, out, s));
	for (int q = 0; q < s->nrun; q++) {
		char path[4300];
		snprintf(path, sizeof path, "%s/metrics.tsv", s->run[q].dir);
		if (!fc_path_exists(path))
			continue;
		FC_TRY(fc_study_read_metrics(&s->run[q], path));
		s->run[q].done = 1;
	}
	return FC_OK;
}
