/* Geometric tables of the control volumes of u, v, w and cells. */
#include "flow/flow_impl.h"

#include <string.h>

void fc_eqgeo_free(fc_eqgeo *e)
{
	fc_free(e->mem);
	memset(e, 0, sizeof *e);
}

fc_status fc_eqgeo_build(const fc_grid *g, int c, fc_eqgeo *e)
{
	memset(e, 0, sizeof *e);
	e->c = c;
	long st[3] = {1, g->sx, (long)g->sx * g->sy};
	e->sc = c >= 0 ? st[c] : 0;
	size_t total = 0;
	int s[3];
	for (int t = 0; t < 3; t++) {
		s[t] = g->n[t] + 2 * FC_NG + 1;
		total += 13 * (size_t)s[t];
	}
	FC_ALLOC(e->mem, total);
	double *m = e->mem;
	for (int t = 0; t < 3; t++) {
		double **tabs[7] = {&e->X[t], &e->W[t], &e->idm[t], &e->lp[t],
		                    &e->rp[t], &e->lm[t], &e->rm[t]};
		for (int q = 0; q < 7; q++) {
			*tabs[q] = m + FC_NG;
			m += s[t];
		}
		for (int a = 0; a < 3; a++) {
			e->g1[a][t] = m + FC_NG;
			m += s[t];
			e->g2[a][t] = m + FC_NG;
			m += s[t];
		}
	}
	for (int t = 0; t < 3; t++) {
		int n = g->n[t];
		const double *x = g->x[t], *xc = g->xc[t], *dx = g->dx[t],
		             *dxc = g->dxc[t];
		double *X = e->X[t];
		for (int i = -FC_NG; i <= n + FC_NG; i++) {
			X[i] = t == c ? x[i] : xc[i];
			e->W[t][i] = t == c ? dxc[i] : dx[i];
		}
		for (int i = -FC_NG; i <= n + FC_NG; i++) {
			int im = i > -FC_NG ? i - 1 : i; /* clamp at the array end */
			int ii = i > -FC_NG ? i : i + 1;
			double xf = t == c ? xc[ii - 1] : x[ii];
			double d = X[ii] - X[ii - 1];
			(void)im;
			e->idm[t][i] = 1.0 / d;
			e->lp[t][i] = (xf - X[ii - 1]) / d;
			e->lm[t][i] = (X[ii] - xf) / d;
			e->rp[t][i] = ii - 2 >= -FC_NG ? d / (X[ii - 1] - X[ii - 2]) : 1.0;
			e->rm[t][i] = ii + 1 <= n + FC_NG ? d / (X[ii + 1] - X[ii]) : 1.0;
		}
		for (int a = 0; a < 3; a++)
			for (int i = -FC_NG; i <= n + FC_NG; i++) {
				double v1, v2;
				double dxi = dx[i];
				double dxm = i > -FC_NG ? dx[i - 1] : dx[i];
				if (c < 0) {
					v1 = 0.0;
					v2 = t == a ? 1.0 : dxi;
				} else if (a == c) {
					v1 = v2 = t == a ? 0.5 : dxi;
				} else if (t == a) {
					v1 = v2 = 1.0;
				} else if (t == c) {
					v1 = 0.5 * dxm;
					v2 = 0.5 * dxi;
				} else {
					v1 = v2 = dxi;
				}
				e->g1[a][t][i] = v1;
				e->g2[a][t][i] = v2;
			}
	}
	for (int a = 0; a < 3; a++) {
		long *o = e->gofs[a];
		if (c < 0) {
			o[0] = o[1] = 0;
			o[2] = o[3] = -st[a];
		} else if (a == c) {
			o[0] = o[1] = o[2] = o[3] = -st[c];
		} else {
			o[0] = 0;
			o[1] = -st[c];
			o[2] = -st[a];
			o[3] = -st[a] - st[c];
		}
	}
	return FC_OK;
}
