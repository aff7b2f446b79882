/* Filling a package by gravity, settling, lowering the lid. */
#include "dem/dem_impl.h"

#include <math.h>
#include <string.h>

/* One settling check: kinetic energy per fruit and fastest surface point. */
static int calm(const fc_dem *d)
{
	double vmax;
	double ke = fc_dem_kinetic(d, &vmax);
	return ke / (d->n ? d->n : 1) < d->o.settle_ke &&
	       vmax < d->o.settle_speed;
}

/* Which fruit keeps a packing from settling (the debug log): the fastest
 * surface point's body, its speed, spin and contacts; and the drift, which
 * tells a fruit that moves from one that shakes in place. */
static void log_fastest(const fc_dem *d, const char *label, double drift)
{
	int im = -1, nc = 0;
	double sm = -1;
	for (int i = 0; i < d->n; i++) {
		double s = fc_dem_surface_speed(d, i);
		if (s > sm) {
			sm = s;
			im = i;
		}
	}
	if (im < 0)
		return;
	for (int c = 0; c < d->nout; c++)
		nc += d->out[c].a == im || d->out[c].b == im;
	fc_vec3 w = fc_dem_omega(d, im), v = d->v[im], x = d->x[im];
	fc_log(FC_LOG_DEBUG, "%s: t %.3f s: fastest fruit %d at (%.4f, %.4f, "
	       "%.4f) m: v (%.2e, %.2e, %.2e) m/s, omega (%.2e, %.2e, %.2e) "
	       "rad/s, %d contacts; every surface point's mean speed since the "
	       "last check below %.3g m/s", label, d->t, im + 1, x.x, x.y, x.z,
	       v.x, v.y, v.z, w.x, w.y, w.z, nc, drift);
}

/* The fastest surface point's mean speed since the last check: how far
 * each fruit's centre moved plus its turn times its largest radius, over
 * the time between; the poses are updated to the current ones. */
static double drift_speed(const fc_dem *d, fc_vec3 *x0, fc_quat *q0,
                          double *t0)
{
	double sm = 0, dt = d->t - *t0;
	for (int i = 0; i < d->n; i++) {
		fc_quat a = q0[i], b = d->q[i];
		double c = fabs(a.w * b.w + a.x * b.x + a.y * b.y + a.z * b.z);
		double turn = 2 * acos(fmin(c, 1.0));
		double s = fc_v3_norm(fc_v3_sub(d->x[i], x0[i])) +
		           turn * d->shape[d->sh[i]].r_max;
		sm = fmax(sm, s);
		x0[i] = d->x[i];
		q0[i] = d->q[i];
	}
	*t0 = d->t;
	return dt > 0 ? sm / dt : HUGE_VAL;
}

static fc_status run_until_settled(fc_dem *d, double t_begin, const char *label,
                                   int *settled)
{
	*settled = 0;
	int ok = 0;
	fc_status s = FC_OK;
	/* the poses at the last check, for the debug log's drift */
	const int dbg = fc_log_get_level() >= FC_LOG_DEBUG;
	fc_vec3 *x0 = NULL;
	fc_quat *q0 = NULL;
	double tp = d->t;
	if (dbg && d->n > 0) {
		x0 = fc_malloc((size_t)d->n, sizeof *x0);
		q0 = fc_malloc((size_t)d->n, sizeof *q0);
		FC_CHECK_GOTO(s, x0 && q0, FC_ERR_NOMEM, done, "out of memory");
		memcpy(x0, d->x, (size_t)d->n * sizeof *x0);
		memcpy(q0, d->q, (size_t)d->n * sizeof *q0);
	}
	double t_next = d->t + d->o.check_interval;
	double t_end = t_begin + d->o.t_max;
	int chunk = (int)ceil(d->o.check_interval / d->dt);
	fc_progress pr;
	fc_progress_begin(&pr, label, d->o.t_max, "s simulated");
	while (d->t < t_end) {
		int left = (int)ceil((t_end - d->t) / d->dt - 1e-9);
		FC_TRY_GOTO(s, fc_dem_step(d, chunk < left ? chunk :
		                                          (left > 0 ? left : 1)),
		            done);
		if (fc_interrupt_requested()) {
			fc_progress_end(&pr, "interrupted");
			s = FC_FAIL(FC_ERR_INTERRUPTED,
			            "packing interrupted at t = %.2f s", d->t);
			goto done;
		}
		double vmax, ke = fc_dem_kinetic(d, &vmax);
		char extra[128];
		snprintf(extra, sizeof extra, "KE/fruit %.2e J, v_max %.3g m/s, %d contacts",
		         ke / (d->n ? d->n : 1), vmax, d->nout);
		fc_progress_update(&pr, d->t - t_begin, extra);
		if (d->t + 1e-12 < t_next)
			continue;
		t_next += d->o.check_interval;
		if (x0)
			log_fastest(d, label, drift_speed(d, x0, q0, &tp));
		if (d->t - t_begin < d->o.t_min)
			continue;
		ok = calm(d) ? ok + 1 : 0;
		if (ok >= d->o.settle_checks) {
			*settled = 1;
			break;
		}
	}
	pr.done = d->t - t_begin;
	fc_progress_end(&pr, *settled ? "settled" : "NOT settled");
done:
	fc_free(x0);
	fc_free(q0);
	return s;
}

fc_status fc_dem_settle(fc_dem *d, int *settled)
{
	if (d->dt <= 0)
		FC_TRY(fc_dem_choose_dt(d, 1.0));
	FC_TRY(run_until_settled(d, d->t, "settling", settled));
	return FC_OK;
}

/* The insertion lattice: x, y inside the inner footprint, layers of
 * nx * ny sites a spacing s apart, with a jitter of half the clearance. */
typedef struct lattice {
	double ox, oy, s, rmax, jit;
	int nx, ny;
	fc_rng g;
} lattice;

static fc_status lattice_setup(fc_dem *d, const fc_fill_opts *o, lattice *L)
{
	fc_vec3 lo, hi;
	fc_package_inner(d->pkg, &lo, &hi);
	double rmax = 0, vol = 0;
	for (int k = 0; k < d->nshape; k++) {
		rmax = fmax(rmax, d->shape[k].r_max);
		vol += d->shape[k].volume / d->nshape;
	}
	double vin = (hi.x - lo.x) * (hi.y - lo.y) * (hi.z - lo.z);
	/* random packings of fruit stay below ~0.64 solid fraction */
	FC_CHECK(o->count * vol <= 0.64 * vin, FC_ERR_ARG,
	         "%d fruit (%.2f L of fruit) cannot fit in %.2f L: at most %d "
	         "would fit",
	         o->count, 1e3 * o->count * vol, 1e3 * vin,
	         (int)(0.64 * vin / vol));
	L->rmax = rmax;
	L->s = 2 * rmax + d->o.gap;
	L->nx = (int)((hi.x - lo.x) / L->s);
	L->ny = (int)((hi.y - lo.y) / L->s);
	FC_CHECK(L->nx >= 1 && L->ny >= 1, FC_ERR_ARG,
	         "the fruit (up to %.0f mm across) do not fit the package's "
	         "inner footprint %.0f x %.0f mm",
	         2e3 * rmax, 1e3 * (hi.x - lo.x), 1e3 * (hi.y - lo.y));
	L->ox = lo.x + 0.5 * ((hi.x - lo.x) - L->nx * L->s) + 0.5 * L->s;
	L->oy = lo.y + 0.5 * ((hi.y - lo.y) - L->ny * L->s) + 0.5 * L->s;
	L->jit = 0.5 * d->o.gap;
	fc_rng_init(&L->g, o->seed, 0x5eed0000ULL);
	return FC_OK;
}

/* Add fruit first .. last-1 (of the fill order) on one layer at height z:
 * shape, position jitter and orientation drawn in that order, so that the
 * fill does not depend on how the layers are timed. */
static fc_status add_sites(fc_dem *d, lattice *L, int first, int last, double z)
{
	for (int i = first; i < last; i++) {
		int k = i % (L->nx * L->ny);
		double x = L->ox + (k % L->nx) * L->s +
		           L->jit * (2 * fc_rng_uniform(&L->g) - 1);
		double y = L->oy + (k / L->nx) * L->s +
		           L->jit * (2 * fc_rng_uniform(&L->g) - 1);
		int shape = (int)fc_rng_below(&L->g, (uint64_t)d->nshape);
		fc_quat q = fc_quat_random(fc_rng_uniform(&L->g),
		                           fc_rng_uniform(&L->g),
		                           fc_rng_uniform(&L->g));
		FC_TRY(fc_dem_add_body(d, shape, fc_v3(x, y, z), q, fc_v3(0, 0, 0),
		                       NULL));
	}
	return FC_OK;
}

/* All layers at once, from just above the box upwards. */
static fc_status place(fc_dem *d, const fc_fill_opts *o, double *z_top)
{
	lattice L;
	FC_TRY(lattice_setup(d, o, &L));
	fc_vec3 lo, hi;
	fc_package_inner(d->pkg, &lo, &hi);
	int per = L.nx * L.ny;
	double z0 = hi.z + L.rmax + d->o.gap;
	for (int first = 0, layer = 0; first < o->count; first += per, layer++) {
		int last = first + per < o->count ? first + per : o->count;
		FC_TRY(add_sites(d, &L, first, last, z0 + layer * L.s));
		*z_top = z0 + layer * L.s + L.rmax;
	}
	return FC_OK;
}

fc_status fc_dem_place(fc_dem *d, const fc_fill_opts *o)
{
	double z;
	FC_CHECK(o->count >= 1, FC_ERR_ARG, "count must be at least 1");
	FC_CHECK(d->nshape >= 1, FC_ERR_ARG, "no shapes to place");
	return place(d, o, &z);
}

/* A tall column (a bin): a layer at a time, each just above the pile and
 * inserted once the last one has had the time to fall a spacing; the drops
 * stay short and few fruit move at once. */
static fc_status place_layered(fc_dem *d, const fc_fill_opts *o, double *z_top)
{
	lattice L;
	FC_TRY(lattice_setup(d, o, &L));
	fc_vec3 lo, hi;
	fc_package_inner(d->pkg, &lo, &hi);
	int per = L.nx * L.ny, nl = (o->count + per - 1) / per;
	double t_layer = 1.2 * sqrt(2 * L.s / d->o.gravity);
	/* the time step for drops of a few spacings */
	FC_TRY(fc_dem_choose_dt(d, sqrt(2 * d->o.gravity * 3 * L.s)));
	fc_progress pr;
	fc_progress_begin(&pr, "filling", nl, "layers");
	for (int first = 0, layer = 0; first < o->count; first += per, layer++) {
		double top = lo.z;
		for (int i = 0; i < d->n; i++)
			top = fmax(top, d->x[i].z + d->shape[d->sh[i]].r_max);
		double z = fmax(lo.z + L.rmax + d->o.gap, top + L.rmax + d->o.gap);
		int last = first + per < o->count ? first + per : o->count;
		FC_TRY(add_sites(d, &L, first, last, z));
		*z_top = z + L.rmax;
		FC_TRY(fc_dem_step(d, (int)ceil(t_layer / d->dt)));
		char extra[64];
		snprintf(extra, sizeof extra, "%d fruit placed", d->n);
		fc_progress_update(&pr, layer + 1, extra);
		if (fc_interrupt_requested())
			return FC_FAIL(FC_ERR_INTERRUPTED, "filling interrupted");
	}
	fc_progress_end(&pr, NULL);
	return FC_OK;
}

static fc_status lower_lid_scans(fc_dem *d, double z_final, int *settled)
{
	double top = -INFINITY;
	for (int i = 0; i < d->n; i++)
		top = fmax(top, d->x[i].z + d->shape[d->sh[i]].r_max);
	double z = fmax(top, z_final);
	fc_dem_set_lid(d, z);
	fc_progress pr;
	fc_progress_begin(&pr, "lid", z - z_final, "m");
	while (z > z_final) {
		z = fmax(z_final, z - d->o.lid_speed * d->dt * 50);
		fc_dem_set_lid(d, z);
		FC_TRY(fc_dem_step(d, 50));
		fc_progress_update(&pr, pr.total - (z - z_final), NULL);
		if (fc_interrupt_requested())
			return FC_FAIL(FC_ERR_INTERRUPTED, "interrupted lowering the lid");
	}
	fc_progress_end(&pr, NULL);
	FC_TRY(run_until_settled(d, d->t, "re-settling", settled));
	return FC_OK;
}

/* The lid and the settling under it, with full node scans every
 * packing.lid_rescan steps: the loaded contacts under a lid persist, and
 * tracked from their last maxima between scans they kept a chatter of
 * ~0.01 m/s in place that never settled (the quick box: 20 s of
 * re-settling with rescans every 20 or 5 steps, 0.7 s with every step). */
static fc_status lower_lid(fc_dem *d, double z_final, int *settled)
{
	int r = d->o.rescan;
	if (d->o.lid_rescan > 0)
		d->o.rescan = d->o.lid_rescan;
	fc_status s = lower_lid_scans(d, z_final, settled);
	d->o.rescan = r;
	return s;
}

fc_status fc_dem_fill(fc_dem *d, const fc_fill_opts *o, fc_fill_stats *st)
{
	FC_CHECK(o->count >= 1, FC_ERR_ARG, "count must be at least 1");
	FC_CHECK(d->nshape >= 1, FC_ERR_ARG, "no shapes to fill with");
	memset(st, 0, sizeof *st);
	double t0 = fc_time_now(), ztop = 0;
	fc_vec3 lo, hi;
	fc_package_inner(d->pkg, &lo, &hi);
	lattice L;
	FC_TRY(lattice_setup(d, o, &L));
	int per = L.nx * L.ny, nl = (o->count + per - 1) / per;
	/* a layer at a time, just above the pile: short drops whatever the
	 * height of the package (all at once stays available through
	 * fc_dem_place, to export a job to another code) */
	int layered = nl >= 1;
	double vimp;
	if (layered) {
		FC_TRY(place_layered(d, o, &ztop));
		vimp = sqrt(2 * d->g * 3 * L.s);
	} else {
		FC_TRY(place(d, o, &ztop));
		vimp = sqrt(2 * d->g * fmax(ztop - lo.z, 0.01));
		FC_TRY(fc_dem_choose_dt(d, vimp));
	}
	fc_log(FC_LOG_INFO,
	       "packing %d fruit: time step %.3g s (Rayleigh %.3g s, Hertz %.3g s "
	       "at %.2f m/s)",
	       o->count, d->dt, d->dt_r, d->dt_h, vimp);
	/* the drop itself takes sqrt(2h/g); settling is judged after it */
	double t_fall = layered ? sqrt(2 * 3 * L.s / d->g) :
	                          sqrt(2 * (ztop - lo.z) / d->g);
	double tmin = d->o.t_min;
	d->o.t_min = fmax(tmin, t_fall);
	/* the fall and the first impacts undamped; then the settling aid */
	int settled = 0;
	double t_free = d->o.t_min, tcap = d->o.t_max;
	fc_status s = FC_OK;
	if (d->o.settle_damping > 0) {
		d->o.t_max = fmin(tcap, t_free);
		s = run_until_settled(d, d->t, "packing", &settled);
		d->o.t_max = tcap - d->t;
		fc_dem_set_damping(d, d->o.settle_damping);
		d->o.t_min = 0;
	}
	if (s == FC_OK && !settled)
		s = run_until_settled(d, d->t, "settling", &settled);
	d->o.t_min = tmin;
	d->o.t_max = tcap;
	FC_TRY(s);
	if (settled && o->lid) {
		double zl = d->pkg->hi.z - d->pkg->board;
		FC_TRY(lower_lid(d, zl, &settled));
	}
	st->settled = settled;
	st->t_settle = d->t;
	st->steps = d->steps;
	st->wall_s = fc_time_now() - t0;
	st->dt = d->dt;
	st->dt_rayleigh = d->dt_r;
	st->dt_hertz = d->dt_h;
	if (!settled)
		FC_WARN("the packing did not settle within %.1f s of simulated "
		        "time (packing.t_max)",
		        d->o.t_max);
	return FC_OK;
}
