/**
# post — figures and reports

Figures are written twice, as PNG and as SVG, through PLplot's cairo
drivers (`pngcairo`, `svgcairo`): line plots (histograms, residual
histories, per-fruit bars), colour maps of 2-D sections with a colour bar,
and renderings of values on triangulated surfaces (painter's algorithm,
orthographic view). A build without PLplot writes nothing and returns
FC_ERR_ARG saying so. PLplot is not thread-safe: call these from one
thread.

Reports: fc_report collects Markdown text, tables and figures and writes
`report.md` and a self-contained `report.html` (figures embedded as data
URIs), both through a temporary file and a rename.
*/
#ifndef FRUITCOOL_POST_H
#define FRUITCOOL_POST_H

#include "fruitcool/core.h"
#include "fruitcool/geom.h"

#ifdef __cplusplus
extern "C" {
#endif

/** One line of a line plot. */
typedef struct fc_fig_series {
	int n;
	const double *x, *y;
	const char *label;  /* legend text (NULL: none) */
	int style;          /* 0 line, 1 points, 2 steps (histogram) */
} fc_fig_series;

typedef struct fc_fig_opts {
	const char *title, *xlabel, *ylabel;
	int logy;           /* 1: logarithmic y axis */
	double xmin, xmax, ymin, ymax; /* equal pairs: from the data */
	int width, height;  /* pixels (0: 800 x 560) */
} fc_fig_opts;

/** Write `base`.png and `base`.svg with the series. */
FC_API fc_status fc_fig_lines(const char *base, const fc_fig_opts *o,
                              const fc_fig_series *s, int ns);

/**
 * Relative frequency histogram of `n` values over [lo, hi] in `nbins` bins,
 * as a step series (frequencies sum to 1 over the bins). `x` and `y` get
 * nbins + 1 step points (caller allocates both).
 */
FC_API void fc_histogram(const double *v, const double *weight, int n,
                         double lo, double hi, int nbins, double *x,
                         double *y);

/**
 * Colour map of a 2-D field: `val` is nx x ny (x fastest) on the cell
 * centres `xc` (nx) and `yc` (ny); NaN marks no data (solid) and is drawn
 * grey. [vmin, vmax] sets the colour scale (equal: from the data).
 */
FC_API fc_status fc_fig_map(const char *base, const fc_fig_opts *o, int nx,
                            int ny, const double *xc, const double *yc,
                            const double *val, double vmin, double vmax,
                            const char *bar_label);

/**
 * Render a surface coloured by a per-triangle value, seen along `view`
 * (unit vector from the camera into the scene) with z up on the page.
 */
FC_API fc_status fc_fig_surface(const char *base, const fc_fig_opts *o,
                                const fc_mesh *m, const double *val,
                                fc_vec3 view, double vmin, double vmax,
                                const char *bar_label);

/* ------------------------------------------------------------------ reports */

typedef struct fc_report fc_report;

FC_API fc_status fc_report_create(const char *title, fc_report **out);
FC_API void fc_report_destroy(fc_report **r);
/** Append Markdown text (a paragraph, a heading "## ...", a list). */
FC_API fc_status fc_report_text(fc_report *r, const char *fmt, ...)
	FC_PRINTF(2, 3);
/** Append a table: `ncol` header cells, then rows of cells (row-major). */
FC_API fc_status fc_report_table(fc_report *r, int ncol, int nrow,
                                 const char *const *head,
                                 const char *const *cells);
/** Append a figure: `png` (path relative to the report's folder) and a
 * caption. */
FC_API fc_status fc_report_figure(fc_report *r, const char *png,
                                  const char *caption);
/** Write DIR/report.md and DIR/report.html. */
FC_API fc_status fc_report_write(const fc_report *r, const char *dir);

#ifdef __cplusplus
}
#endif
#endif
