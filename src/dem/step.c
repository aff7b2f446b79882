/* DEM time loop: broad phase, forces, and the symplectic integrator. */
#include "dem/dem_impl.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>
#ifdef FC_HAVE_OPENMP
#include <omp.h>
#endif

/* Key of a pair or a body-wall contact; sorting by key sorts by body a. */
static uint64_t pair_key(int a, int b)
{
	uint32_t code = b >= 0 ? (uint32_t)b : 0x80000000u | (uint32_t)(-1 - b);
	return ((uint64_t)(uint32_t)a << 32) | code;
}

int fc_dem_wall_plane(const fc_dem *d, int w, fc_vec3 *n, double *c)
{
	const fc_wall *wl = &d->pkg->wall[w];
	if (w == FC_WALL_LID) {
		if (!isfinite(d->lid_z))
			return 0;
		*n = fc_v3(0, 0, -1);
		*c = -d->lid_z;
		return 1;
	}
	if (!wl->present)
		return 0;
	*n = wl->n;
	*c = wl->c;
	return 1;
}

/* ---------------------------------------------------------------- broad phase */

static fc_status broad_phase(fc_dem *d)
{
	d->np = 0;
	if (d->n < 2)
		return FC_OK;
	double rmax = 0;
	fc_vec3 lo = d->x[0], hi = d->x[0];
	for (int i = 0; i < d->n; i++) {
		rmax = fmax(rmax, d->shape[d->sh[i]].r_max);
		lo = fc_v3(fmin(lo.x, d->x[i].x), fmin(lo.y, d->x[i].y),
		           fmin(lo.z, d->x[i].z));
		hi = fc_v3(fmax(hi.x, d->x[i].x), fmax(hi.y, d->x[i].y),
		           fmax(hi.z, d->x[i].z));
	}
	double h = 2 * rmax * 1.0001;
	int nx = (int)((hi.x - lo.x) / h) + 1, ny = (int)((hi.y - lo.y) / h) + 1,
	    nz = (int)((hi.z - lo.z) / h) + 1;
	/* a sparse cloud would make too many cells: coarsen */
	while ((double)nx * ny * nz > 8.0 * d->n + 64) {
		h *= 1.5;
		nx = (int)((hi.x - lo.x) / h) + 1;
		ny = (int)((hi.y - lo.y) / h) + 1;
		nz = (int)((hi.z - lo.z) / h) + 1;
	}
	int nc = nx * ny * nz;
	if (nc > d->ncell) {
		fc_free(d->cell_head);
		d->cell_head = fc_malloc((size_t)nc, sizeof(int));
		FC_CHECK(d->cell_head, FC_ERR_NOMEM, "out of memory");
		d->ncell = nc;
	}
	fc_free(d->cell_next);
	d->cell_next = fc_malloc((size_t)d->n, sizeof(int));
	FC_CHECK(d->cell_next, FC_ERR_NOMEM, "out of memory");
	for (int c = 0; c < nc; c++)
		d->cell_head[c] = -1;
	/* insert in reverse so that each cell lists bodies in ascending order */
	for (int i = d->n - 1; i >= 0; i--) {
		int cx = (int)((d->x[i].x - lo.x) / h), cy = (int)((d->x[i].y - lo.y) / h),
		    cz = (int)((d->x[i].z - lo.z) / h);
		int c = (cz * ny + cy) * nx + cx;
		d->cell_next[i] = d->cell_head[c];
		d->cell_head[c] = i;
	}
	for (int i = 0; i < d->n; i++) {
		int cx = (int)((d->x[i].x - lo.x) / h), cy = (int)((d->x[i].y - lo.y) / h),
		    cz = (int)((d->x[i].z - lo.z) / h);
		double ri = d->shape[d->sh[i]].r_max;
		for (int dz = -1; dz <= 1; dz++)
			for (int dy = -1; dy <= 1; dy++)
				for (int dx = -1; dx <= 1; dx++) {
					int X = cx + dx, Y = cy + dy, Z = cz + dz;
					if (X < 0 || Y < 0 || Z < 0 || X >= nx ||
					    Y >= ny || Z >= nz)
						continue;
					for (int j = d->cell_head[(Z * ny + Y) * nx + X];
					     j >= 0; j = d->cell_next[j]) {
						if (j <= i)
							continue;
						double rr = ri + d->shape[d->sh[j]].r_max;
						if (fc_v3_norm2(fc_v3_sub(d->x[j], d->x[i])) >
						    rr * rr)
							continue;
						if (d->np == d->cap_p) {
							int cap = d->cap_p ? 2 * d->cap_p : 1024;
							int *a = fc_realloc(d->pa, (size_t)cap,
							                    sizeof *a);
							if (a)
								d->pa = a;
							int *b = fc_realloc(d->pb, (size_t)cap,
							                    sizeof *b);
							if (b)
								d->pb = b;
							FC_CHECK(a && b, FC_ERR_NOMEM,
							         "out of memory");
							d->cap_p = cap;
						}
						d->pa[d->np] = i;
						d->pb[d->np] = j;
						d->np++;
					}
				}
	}
	return FC_OK;
}

/* ---------------------------------------------------------------- forces */

/* The old contacts with this key (the array is sorted by key). */
static const dem_contact *find_old(const fc_dem *d, uint64_t key, int *n)
{
	int lo = 0, hi = d->nc;
	while (lo < hi) {
		int mid = (lo + hi) / 2;
		if (d->c[mid].key < key)
			lo = mid + 1;
		else
			hi = mid;
	}
	int k = lo;
	while (k < d->nc && d->c[k].key == key)
		k++;
	*n = k - lo;
	return d->c + lo;
}

static int cmp_contact(const void *x, const void *y)
{
	const dem_contact *a = x, *b = y;
	if (a->key != b->key)
		return a->key < b->key ? -1 : 1;
	/* zones of one key keep their order (qsort is not stable) */
	if (a->x.x < b->x.x)
		return -1;
	return a->x.x > b->x.x;
}

static fc_status compute_forces(fc_dem *d)
{
	for (int i = 0; i < d->n; i++) {
		d->f[i] = fc_v3(0, 0, -d->g * d->m[i]);
		d->tq[i] = fc_v3(0, 0, 0);
	}
	FC_TRY(broad_phase(d));
	int nitem = d->np + d->n * FC_WALL_COUNT;
	if ((size_t)nitem * DEM_MAX_ZONES > (size_t)d->cap_res) {
		fc_free(d->res);
		fc_free(d->nres);
		d->cap_res = nitem * DEM_MAX_ZONES;
		d->res = fc_malloc((size_t)d->cap_res, sizeof *d->res);
		d->nres = fc_malloc((size_t)nitem, sizeof *d->nres);
		FC_CHECK(d->res && d->nres, FC_ERR_NOMEM, "out of memory");
	}
	int nnmax = 0;
	for (int k = 0; k < d->nshape; k++)
		nnmax = nnmax > d->shape[k].nn ? nnmax : d->shape[k].nn;
	for (int t = 0; t < d->nthreads; t++)
		FC_TRY(fc_dem_scratch_reserve(&d->scr[t], nnmax));
	int full = (d->steps % d->o.rescan) == 0;
	/* threads pay off only with enough work: each parallel region costs a
	 * barrier, and a busy machine makes barriers slow */
#pragma omp parallel for schedule(dynamic, 16) if (nitem > 1024)
	for (int it = 0; it < nitem; it++) {
		int tid = 0;
#ifdef FC_HAVE_OPENMP
		tid = omp_get_thread_num();
#endif
		dem_scratch *s = &d->scr[tid];
		dem_contact *out = d->res + (size_t)it * DEM_MAX_ZONES;
		int a, b;
		if (it < d->np) {
			a = d->pa[it];
			b = d->pb[it];
		} else {
			a = (it - d->np) / FC_WALL_COUNT;
			b = -1 - (it - d->np) % FC_WALL_COUNT;
		}
		uint64_t key = pair_key(a, b);
		int nold;
		const dem_contact *old = find_old(d, key, &nold);
		int k = b >= 0 ? fc_dem_pair_contacts(d, s, a, b, old, nold, full, out) :
		                 fc_dem_wall_contacts(d, s, a, -1 - b, old, nold, full,
		                                      out);
		for (int z = 0; z < k; z++) {
			out[z].key = key;
			out[z].a = a;
			out[z].b = b;
			if (out[z].w > 0) /* not a clearance record */
				fc_dem_contact_force(d, &out[z]);
		}
		d->nres[it] = k;
	}
	/* serial gather in item order: deterministic for any thread count */
	int total = 0;
	for (int it = 0; it < nitem; it++)
		total += d->nres[it];
	if (total > d->cap_c) {
		dem_contact *c = fc_malloc((size_t)total, sizeof *c);
		FC_CHECK(c, FC_ERR_NOMEM, "out of memory");
		fc_free(d->c);
		d->c = c;
		d->cap_c = total;
		fc_free(d->out);
		d->out = fc_malloc((size_t)total, sizeof *d->out);
		FC_CHECK(d->out, FC_ERR_NOMEM, "out of memory");
		d->cap_out = total;
	}
	int m = 0;
	for (int it = 0; it < nitem; it++)
		for (int z = 0; z < d->nres[it]; z++) {
			const dem_contact *c = &d->res[(size_t)it * DEM_MAX_ZONES + z];
			d->c[m++] = *c;
			if (!(c->w > 0))
				continue; /* a clearance record: no force */
			int a = c->a;
			d->f[a] = fc_v3_add(d->f[a], c->f);
			d->tq[a] = fc_v3_add(d->tq[a],
			                     fc_v3_cross(fc_v3_sub(c->x, d->x[a]), c->f));
			fc_vec3 mroll = fc_v3_add(c->mr, c->md);
			d->tq[a] = fc_v3_axpy(d->tq[a], c->w, mroll);
			if (c->b >= 0) {
				int b = c->b;
				d->f[b] = fc_v3_sub(d->f[b], c->f);
				d->tq[b] = fc_v3_sub(
					d->tq[b],
					fc_v3_cross(fc_v3_sub(c->x, d->x[b]), c->f));
				d->tq[b] = fc_v3_axpy(d->tq[b], -c->w, mroll);
			}
		}
	if (d->damping > 0) {
		/* Cundall local damping: each component reduced against the
		 * motion by a fraction of its magnitude */
		const double lam = d->damping;
		for (int i = 0; i < d->n; i++) {
			fc_vec3 w = fc_dem_omega(d, i);
			for (int k = 0; k < 3; k++) {
				double f = fc_v3_get(d->f[i], k), v = fc_v3_get(d->v[i], k);
				double t = fc_v3_get(d->tq[i], k), o = fc_v3_get(w, k);
				fc_v3_set(&d->f[i], k, f - lam * fabs(f) * (v > 0 ? 1 : (v < 0 ? -1 : 0)));
				fc_v3_set(&d->tq[i], k, t - lam * fabs(t) * (o > 0 ? 1 : (o < 0 ? -1 : 0)));
			}
		}
	}
	d->nc = m;
	qsort(d->c, (size_t)m, sizeof *d->c, cmp_contact);
	d->forces_valid = 1;
	d->nout = 0;
	for (int i = 0; i < m; i++) {
		const dem_contact *c = &d->c[i];
		if (!(c->w > 0))
			continue;
		fc_dem_contact o = {c->a, c->b, c->depth, c->n, c->x, c->f};
		d->out[d->nout++] = o;
	}
	return FC_OK;
}

/* ---------------------------------------------------------------- integration */

/* Free rotation of body i over h: Strang splitting of the kinetic energy
 * into rotations about the principal axes, each exact. L is untouched. */
static void rotate_free(fc_dem *d, int i, double h)
{
	fc_quat q = d->q[i];
	fc_vec3 p = fc_quat_rotate_inv(q, d->L[i]); /* body-frame momentum */
	const double ii[3] = {d->inv_i[i].x, d->inv_i[i].y, d->inv_i[i].z};
	const int axis[5] = {0, 1, 2, 1, 0};
	const double frac[5] = {0.5, 0.5, 1.0, 0.5, 0.5};
	for (int s = 0; s < 5; s++) {
		int a = axis[s];
		double th = fc_v3_get(p, a) * ii[a] * frac[s] * h;
		if (!(fabs(th) > 0)) /* at rest about this axis */
			continue;
		fc_vec3 e = fc_v3(0, 0, 0);
		fc_v3_set(&e, a, 1.0);
		/* the body turns by th about e: in the body frame the fixed
		 * world momentum turns by -th */
		fc_quat r = fc_quat_from_axis_angle(e, th);
		p = fc_quat_rotate_inv(r, p);
		q = fc_quat_mul(q, r);
	}
	d->q[i] = fc_quat_normalize(q);
}

static fc_status check_state(const fc_dem *d)
{
	const fc_package *p = d->pkg;
	for (int i = 0; i < d->n; i++) {
		fc_vec3 x = d->x[i];
		double r = d->shape[d->sh[i]].r_max;
		if (!isfinite(x.x) || !isfinite(x.y) || !isfinite(x.z) ||
		    !isfinite(d->v[i].x + d->v[i].y + d->v[i].z))
			return FC_FAIL(FC_ERR_DIVERGED,
			               "fruit %d: position or velocity is not finite "
			               "at t = %.4f s (time step too large?)",
			               i + 1, d->t);
		if (x.x < p->lo.x - r || x.x > p->hi.x + r || x.y < p->lo.y - r ||
		    x.y > p->hi.y + r || x.z < p->lo.z - r)
			return FC_FAIL(FC_ERR_DIVERGED,
			               "fruit %d left the package at (%.1f, %.1f, %.1f) "
			               "mm, t = %.4f s",
			               i + 1, 1e3 * x.x, 1e3 * x.y, 1e3 * x.z, d->t);
	}
	return FC_OK;
}

fc_status fc_dem_step(fc_dem *d, int nsteps)
{
	FC_CHECK(d->dt > 0, FC_ERR_ARG,
	         "no time step: call fc_dem_choose_dt or set packing.dt");
	const double dt = d->dt, h = 0.5 * dt;
	if (!d->forces_valid)
		FC_TRY(compute_forces(d));
	for (int s = 0; s < nsteps; s++) {
#pragma omp parallel for schedule(static) if (d->n > 2000)
		for (int i = 0; i < d->n; i++) {
			d->v[i] = fc_v3_axpy(d->v[i], h / d->m[i], d->f[i]);
			d->L[i] = fc_v3_axpy(d->L[i], h, d->tq[i]);
			d->x[i] = fc_v3_axpy(d->x[i], dt, d->v[i]);
			rotate_free(d, i, dt);
		}
		d->t += dt;
		d->steps++;
		FC_TRY(compute_forces(d));
#pragma omp parallel for schedule(static) if (d->n > 2000)
		for (int i = 0; i < d->n; i++) {
			d->v[i] = fc_v3_axpy(d->v[i], h / d->m[i], d->f[i]);
			d->L[i] = fc_v3_axpy(d->L[i], h, d->tq[i]);
		}
		if (d->steps % 64 == 0 || s == nsteps - 1)
			FC_TRY(check_state(d));
	}
	return FC_OK;
}
