/* Packing analysis: fill height, solid fractions, coordination, overlaps. */
#include "dem/dem_impl.h"

#include <math.h>
#include <string.h>

/* Is x inside any body? Bodies are few near a point: test those whose
 * bounding sphere contains it. */
static int in_any(const fc_dem *d, fc_vec3 x)
{
	for (int i = 0; i < d->n; i++) {
		double r = d->shape[d->sh[i]].r_max;
		if (fc_v3_norm2(fc_v3_sub(x, d->x[i])) < r * r &&
		    fc_dem_inside_body(d, i, x))
			return 1;
	}
	return 0;
}

/* Height of the free surface over (x, y): the highest fruit surface point
 * above it (floor if none), by marching down from the top. */
static double surface_height(const fc_dem *d, double x, double y, double zlo,
                             double ztop)
{
	double best = zlo;
	for (int i = 0; i < d->n; i++) {
		const dem_shape *s = &d->shape[d->sh[i]];
		double dx = x - d->x[i].x, dy = y - d->x[i].y;
		if (dx * dx + dy * dy > s->r_max * s->r_max)
			continue;
		double hz = sqrt(s->r_max * s->r_max - dx * dx - dy * dy);
		double z1 = fmin(d->x[i].z + hz, ztop), z0 = d->x[i].z - hz;
		if (z1 <= best)
			continue;
		/* march down in 0.5 mm steps */
		for (double z = z1; z > fmax(z0, best); z -= 5e-4)
			if (fc_dem_inside_body(d, i, fc_v3(x, y, z))) {
				best = fmax(best, z);
				break;
			}
	}
	return best;
}

fc_status fc_dem_analyse(fc_dem *d, int samples, uint64_t seed,
                         fc_packing_stats *st)
{
	memset(st, 0, sizeof *st);
	fc_vec3 lo, hi;
	fc_package_inner(d->pkg, &lo, &hi);
	st->count = d->n;
	st->v_inner = (hi.x - lo.x) * (hi.y - lo.y) * (hi.z - lo.z);
	double top = lo.z, dmean = 0;
	for (int i = 0; i < d->n; i++) {
		const dem_shape *s = &d->shape[d->sh[i]];
		st->v_fruit += s->volume;
		st->a_fruit += s->area;
		dmean += 2 * s->r_eq / d->n;
		/* the top of the highest fruit: its highest surface node */
		fc_mat3 R = fc_quat_to_mat3(d->q[i]);
		for (int k = 0; k < s->nn; k++)
			top = fmax(top, d->x[i].z + fc_m3_mul_v(&R, s->node[k]).z);
	}
	st->fill_top = top - lo.z;
	st->solid_box = st->v_fruit / st->v_inner;
	/* mean free-surface height over a 20 x 20 grid of columns */
	const int ng = 20;
	double hsum = 0;
	for (int j = 0; j < ng; j++)
		for (int i = 0; i < ng; i++) {
			double x = lo.x + (hi.x - lo.x) * (i + 0.5) / ng;
			double y = lo.y + (hi.y - lo.y) * (j + 0.5) / ng;
			hsum += surface_height(d, x, y, lo.z, top + 1e-3);
		}
	st->fill_mean = hsum / (ng * ng) - lo.z;
	/* solid fractions of the volume under the free surface and of the
	 * core (one mean diameter away from the walls and the surface) by
	 * Monte Carlo, with their standard errors */
	fc_rng g;
	fc_rng_init(&g, seed, 0xa11a1ULL);
	int nf = 0, hf = 0, ncore = 0, hcore = 0;
	double zf = lo.z + st->fill_mean;
	for (int k = 0; k < samples; k++) {
		fc_vec3 x = fc_v3(lo.x + (hi.x - lo.x) * fc_rng_uniform(&g),
		                  lo.y + (hi.y - lo.y) * fc_rng_uniform(&g),
		                  lo.z + (zf - lo.z) * fc_rng_uniform(&g));
		int in = in_any(d, x);
		nf++;
		hf += in;
		if (x.x > lo.x + dmean && x.x < hi.x - dmean && x.y > lo.y + dmean &&
		    x.y < hi.y - dmean && x.z > lo.z + dmean && x.z < zf - dmean) {
			ncore++;
			hcore += in;
		}
	}
	if (nf) {
		st->solid_fill = (double)hf / nf;
		st->err_fill = sqrt(st->solid_fill * (1 - st->solid_fill) / nf);
	}
	if (ncore) {
		st->solid_core = (double)hcore / ncore;
		st->err_core = sqrt(st->solid_core * (1 - st->solid_core) / ncore);
	}
	int nff = 0, nfw = 0;
	for (int i = 0; i < d->nout; i++) {
		const fc_dem_contact *c = &d->out[i];
		if (c->b >= 0)
			nff++;
		else
			nfw++;
		if (c->depth > st->max_overlap)
			st->max_overlap = c->depth;
	}
	st->coordination = d->n ? 2.0 * nff / d->n : 0;
	st->wall_contacts = d->n ? (double)nfw / d->n : 0;
	st->max_overlap_rel = dmean > 0 ? st->max_overlap / dmean : 0;
	return FC_OK;
}
