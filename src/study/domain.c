/* The CFD domain of a study: grid nodes around the package, the inlet
 * velocity of an airflow rate. */
#include "fruitcool/study.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

enum { FEAT_MAX = 512 };

static int cmp_double(const void *a, const void *b)
{
	double x = *(const double *)a, y = *(const double *)b;
	return (x > y) - (x < y);
}

/* Coordinates along axis `a` that no cell should straddle, sorted: the
 * outer and inner faces of the package's boards and the edges of its vent
 * holes (of holes whose sides run along the axes). Cells then fill the
 * board thickness and the open width of every hole exactly, so that the
 * open area, which sets the box pressure drop, does not depend on where
 * the grid happens to fall (cells are open or board by their centre). */
static int feature_points(const fc_package *pkg, int a, double *x)
{
	int n = 0;
	for (int w = 0; w < FC_WALL_COUNT; w++) {
		const fc_wall *wl = &pkg->wall[w];
		if (!wl->present)
			continue;
		if (wl->axis == a) {
			double o = wl->high ? fc_v3_get(pkg->hi, a) :
			                      fc_v3_get(pkg->lo, a);
			if (n + 2 <= FEAT_MAX) {
				x[n++] = o;
				x[n++] = wl->high ? o - wl->thickness : o + wl->thickness;
			}
			continue;
		}
		int along_u = wl->ua == a;
		if (!along_u && wl->va != a)
			continue;
		for (int q = 0; q < wl->nholes && n + 2 <= FEAT_MAX; q++) {
			const fc_hole *h = &wl->holes[q];
			int straight = fabs(sin(2 * h->angle)) < 1e-9;
			if (!straight && h->shape != FC_HOLE_CIRCLE)
				continue;
			double u0, u1, v0, v1;
			fc_hole_bounds(h, &u0, &u1, &v0, &v1);
			x[n++] = along_u ? wl->ou + u0 : wl->ov + v0;
			x[n++] = along_u ? wl->ou + u1 : wl->ov + v1;
		}
	}
	qsort(x, (size_t)n, sizeof *x, cmp_double);
	return n;
}

/* Nodes from a to b: cells of at most `h` between c0 and c1 (inside
 * [a, b]), breaking at the sorted `feat` points, growing
 * by `g` per cell outside up to `hmax`. Returns the node count (n + 1)
 * written to x (NULL: count only). */
static int axis_nodes(double a, double b, double c0, double c1, double h,
                      double hmax, double g, const double *feat, int nfeat,
                      double *x)
{
	/* the core: between successive breakpoints (c0, the features inside,
	 * c1) a whole number of equal cells no wider than h */
	double bp[FEAT_MAX + 2];
	int nb = 0;
	bp[nb++] = c0;
	for (int q = 0; q < nfeat; q++)
		if (feat[q] > bp[nb - 1] + 0.2 * h && feat[q] < c1 - 0.2 * h)
			bp[nb++] = feat[q];
	bp[nb++] = c1;
	int n = 0;
	double tmp[4096];
	/* the cell next to c0, where the growth upstream starts */
	double hc = (bp[1] - bp[0]) / (int)ceil((bp[1] - bp[0]) / h - 1e-9);
	/* upstream: from c0 backwards */
	int nu = 0;
	double s = c0, w = hc;
	while (s - a > 1e-12 && nu < 4096) {
		w = fmin(w * g, hmax);
		if (s - w < a + 0.5 * w)
			w = s - a; /* the last cell ends on a */
		s -= w;
		tmp[nu++] = s;
	}
	for (int k = nu - 1; k >= 0; k--) {
		if (x)
			x[n] = tmp[k];
		n++;
	}
	for (int q = 0; q + 1 < nb; q++) {
		int nc = (int)ceil((bp[q + 1] - bp[q]) / h - 1e-9);
		for (int k = q == 0 ? 0 : 1; k <= nc; k++) {
			if (x)
				x[n] = k == nc ? bp[q + 1] :
				                 bp[q] + k * (bp[q + 1] - bp[q]) / nc;
			n++;
		}
		hc = (bp[q + 1] - bp[q]) / nc;
	}
	s = c1;
	w = hc;
	while (b - s > 1e-12 && n < 99999) {
		w = fmin(w * g, hmax);
		if (s + w > b - 0.5 * w)
			w = b - s;
		s += w;
		if (x)
			x[n] = s;
		n++;
	}
	return n;
}

fc_status fc_study_grid(const fc_params *p, const fc_package *pkg,
                        fc_grid_opts *go, double *nodes[3])
{
	const fc_params_study *s = &p->study;
	FC_CHECK(s->cell_far >= s->cell, FC_ERR_ARG,
	         "study.cell_far = %g m must not be smaller than study.cell = %g m",
	         s->cell_far, s->cell);
	fc_grid_opts_default(go);
	for (int a = 0; a < 3; a++)
		nodes[a] = NULL;
	/* x: air before and after, cells of study.cell over the package and
	 * margin cells around it, growing outside; y, z: the package's outer
	 * cross-section, symmetry planes on its outer faces (a package in a
	 * stack) */
	const int margin = 2;
	const double plo[3] = {pkg->lo.x, pkg->lo.y, pkg->lo.z};
	const double phi[3] = {pkg->hi.x, pkg->hi.y, pkg->hi.z};
	for (int k = 0; k < 3; k++) {
		double a = plo[k], b = phi[k], c0 = a, c1 = b;
		if (k == 0) {
			a -= s->upstream;
			b += s->downstream;
			c0 = fmax(a, plo[k] - margin * s->cell);
			c1 = fmin(b, phi[k] + margin * s->cell);
		}
		double feat[FEAT_MAX];
		int nf = feature_points(pkg, k, feat);
		int nk = axis_nodes(a, b, c0, c1, s->cell, s->cell_far, s->growth,
		                    feat, nf, NULL);
		FC_CHECK(nk < 100000, FC_ERR_ARG, "too many cells along %c",
		         "xyz"[k]);
		nodes[k] = fc_malloc((size_t)nk, sizeof(double));
		FC_CHECK(nodes[k], FC_ERR_NOMEM, "out of memory");
		axis_nodes(a, b, c0, c1, s->cell, s->cell_far, s->growth, feat, nf,
		           nodes[k]);
		go->n[k] = nk - 1;
		go->lo[k] = a;
		go->len[k] = b - a;
		go->stretch[k] = 1;
		go->nodes[k] = nodes[k];
	}
	return FC_OK;
}

double fc_study_inlet_velocity(double rate, double mass, double area)
{
	/* litres of air per kg of fruit per second -> m3/s over the frontal
	 * area */
	return rate * 1e-3 * mass / area;
}

int fc_study_parse_list(const char *s, double *v, int max)
{
	int n = 0;
	while (*s && n < max) {
		char *e;
		double x = strtod(s, &e);
		if (e == s)
			return -1;
		v[n++] = x;
		s = e;
		while (*s == ' ' || *s == ',' || *s == '\t')
			s++;
	}
	return n;
}
