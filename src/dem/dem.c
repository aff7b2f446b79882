/* DEM: templates, bodies, time integration and the force loop. */
#include "dem/dem_impl.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>
#ifdef FC_HAVE_OPENMP
#include <omp.h>
#endif

fc_dem_opts fc_dem_opts_default(void)
{
	fc_params p;
	fc_params_default(&p);
	fc_dem_opts o;
	fc_status s = fc_dem_opts_from_params(&p, &o);
	(void)s; /* the defaults always pass (unit test) */
	return o;
}

fc_status fc_dem_material_check(const fc_dem_material *m)
{
	FC_CHECK(m->density > 0, FC_ERR_ARG, "fruit density %g must be positive",
	         m->density);
	FC_CHECK(m->E > 0 && m->E_wall > 0, FC_ERR_ARG,
	         "Young's modulus must be positive (fruit %g Pa, wall %g Pa)",
	         m->E, m->E_wall);
	FC_CHECK(m->nu >= 0 && m->nu < 0.5 && m->nu_wall >= 0 && m->nu_wall < 0.5,
	         FC_ERR_ARG, "Poisson ratios must lie in [0, 0.5)");
	FC_CHECK(m->restitution > 0 && m->restitution <= 1, FC_ERR_ARG,
	         "coefficient of restitution %g must lie in (0, 1]",
	         m->restitution);
	FC_CHECK(m->mu_ff >= 0 && m->mu_fw >= 0 && m->mu_roll >= 0, FC_ERR_ARG,
	         "friction coefficients must not be negative");
	return FC_OK;
}

fc_status fc_dem_opts_from_params(const fc_params *p, fc_dem_opts *o)
{
	const fc_params_packing *k = &p->packing;
	memset(o, 0, sizeof *o);
	o->mat.density = k->density;
	o->mat.E = k->youngs_modulus;
	o->mat.nu = k->poisson;
	o->mat.E_wall = k->wall_modulus;
	o->mat.nu_wall = k->wall_poisson;
	o->mat.restitution = k->restitution;
	o->mat.mu_ff = k->friction_fruit;
	o->mat.mu_fw = k->friction_wall;
	o->mat.mu_roll = k->rolling_friction;
	o->mat.eta_roll = k->rolling_damping;
	o->gravity = 9.81;
	o->dt = k->dt;
	o->t_max = k->t_max;
	o->nodes = (int)k->nodes;
	o->lut_size = (int)k->lut_size;
	o->sh_degree = (int)k->sh_degree;
	o->settle_ke = k->settle_energy;
	o->settle_speed = k->settle_speed;
	o->settle_checks = (int)k->settle_checks;
	o->check_interval = k->check_interval;
	o->t_min = k->t_min;
	o->gap = k->gap;
	o->lid_speed = k->lid_speed;
	o->rescan = (int)k->rescan;
	o->lid_rescan = (int)k->lid_rescan;
	o->settle_damping = k->settle_damping;
	FC_TRY(fc_dem_material_check(&o->mat));
	return FC_OK;
}

fc_status fc_dem_create(const fc_dem_opts *o, const fc_package *pkg,
                        fc_dem **out)
{
	*out = NULL;
	FC_TRY(fc_dem_material_check(&o->mat));
	FC_CHECK(o->nodes >= 20, FC_ERR_ARG, "at least 20 surface nodes");
	fc_dem *d;
	FC_CALLOC(d, 1);
	d->o = *o;
	d->g = o->gravity;
	d->lid_z = INFINITY;
	d->dt = o->dt;
	if (d->o.rescan < 1)
		d->o.rescan = 1;
	fc_status st = fc_package_copy(pkg, &d->pkg);
	if (st != FC_OK) {
		fc_free(d);
		return st;
	}
	/* the DEM lowers its own lid; the package's lid wall is its final
	 * position */
	for (int w = 0; w < FC_WALL_COUNT; w++) {
		const fc_wall *wl = &d->pkg->wall[w];
		if (!wl->nholes || w == FC_WALL_LID)
			continue;
		st = fc_wall_rim_points(wl, 0.0015, &d->rim[w], &d->nrim[w]);
		if (st == FC_OK && d->nrim[w]) {
			d->rim_loop[w] = fc_malloc((size_t)d->nrim[w], sizeof(int));
			d->rim_len[w] = fc_malloc((size_t)d->nrim[w], sizeof(int));
			if (!d->rim_loop[w] || !d->rim_len[w])
				st = FC_FAIL(FC_ERR_NOMEM, "out of memory");
		}
		if (st != FC_OK) {
			fc_dem_destroy(&d);
			return st;
		}
		/* fc_wall_rim_points emits, per hole, ns points on the inner
		 * and the outer face interleaved: loops of stride 2 */
		int i0 = 0;
		for (int k = 0; k < wl->nholes; k++) {
			int ns = 0;
			/* count this hole's points: the same formula as the
			 * sampler, recovered from the remaining points */
			double per;
			const fc_hole *h = &wl->holes[k];
			if (h->shape == FC_HOLE_CIRCLE)
				per = FC_PI * h->w;
			else if (h->shape == FC_HOLE_SLOT)
				per = 2 * (h->w - h->h) + FC_PI * h->h;
			else
				per = 2 * (h->w + h->h);
			ns = (int)ceil(per / 0.0015);
			for (int i = 0; i < 2 * ns; i++) {
				d->rim_loop[w][i0 + i] = i0;
				d->rim_len[w][i0 + i] = 2 * ns;
			}
			i0 += 2 * ns;
		}
	}
#ifdef FC_HAVE_OPENMP
	d->nthreads = omp_get_max_threads();
#else
	d->nthreads = 1;
#endif
	d->scr = fc_calloc((size_t)d->nthreads, sizeof *d->scr);
	if (!d->scr) {
		fc_dem_destroy(&d);
		return FC_FAIL(FC_ERR_NOMEM, "out of memory");
	}
	*out = d;
	return FC_OK;
}

static void shape_free(dem_shape *s)
{
	fc_radial_lut_destroy(&s->lut);
	fc_free(s->node);
	fc_free(s->node_u);
	fc_free(s->nbr);
}

void fc_dem_destroy(fc_dem **dp)
{
	if (!dp || !*dp)
		return;
	fc_dem *d = *dp;
	for (int i = 0; i < d->nshape; i++)
		shape_free(&d->shape[i]);
	fc_free(d->shape);
	fc_free(d->sh);
	fc_free(d->m);
	fc_free(d->inv_i);
	fc_free(d->x);
	fc_free(d->v);
	fc_free(d->L);
	fc_free(d->q);
	fc_free(d->f);
	fc_free(d->tq);
	for (int w = 0; w < FC_WALL_COUNT; w++) {
		fc_free(d->rim[w]);
		fc_free(d->rim_loop[w]);
		fc_free(d->rim_len[w]);
	}
	fc_free(d->c);
	fc_free(d->out);
	if (d->scr)
		for (int t = 0; t < d->nthreads; t++) {
			fc_free(d->scr[t].mark);
			fc_free(d->scr[t].stack);
			fc_free(d->scr[t].phi);
			fc_free(d->scr[t].pen);
		}
	fc_free(d->scr);
	fc_free(d->pa);
	fc_free(d->pb);
	fc_free(d->cell_head);
	fc_free(d->cell_next);
	fc_free(d->res);
	fc_free(d->nres);
	fc_sh_projector_destroy(&d->proj);
	fc_package_destroy(&d->pkg);
	fc_free(d);
	*dp = NULL;
}

fc_status fc_dem_scratch_reserve(dem_scratch *s, int nn)
{
	if (s->cap >= nn)
		return FC_OK;
	fc_free(s->mark);
	fc_free(s->stack);
	fc_free(s->phi);
	fc_free(s->pen);
	s->mark = fc_calloc((size_t)nn, sizeof *s->mark);
	s->stack = fc_malloc((size_t)nn, sizeof *s->stack);
	s->phi = fc_malloc((size_t)nn, sizeof *s->phi);
	s->pen = fc_malloc((size_t)nn, sizeof *s->pen);
	s->cap = nn;
	FC_CHECK(s->mark && s->stack && s->phi && s->pen, FC_ERR_NOMEM,
	         "out of memory");
	return FC_OK;
}

/* ---------------------------------------------------------------- templates */

static fc_status grow_shapes_to(fc_dem *d, int want)
{
	if (want <= d->cap_shape)
		return FC_OK;
	int cap = d->cap_shape ? 2 * d->cap_shape : 16;
	if (cap < want)
		cap = want;
	dem_shape *s = fc_realloc(d->shape, (size_t)cap, sizeof *s);
	FC_CHECK(s, FC_ERR_NOMEM, "out of memory");
	d->shape = s;
	d->cap_shape = cap;
	return FC_OK;
}

static fc_status grow_shapes(fc_dem *d)
{
	return grow_shapes_to(d, d->nshape + 1);
}

/* Fibonacci nodes on the template and their nearest neighbours. */
static fc_status make_nodes(dem_shape *s, int nn)
{
	s->nn = nn;
	s->node = fc_malloc((size_t)nn, sizeof *s->node);
	s->node_u = fc_malloc((size_t)nn, sizeof *s->node_u);
	s->nbr = fc_malloc((size_t)nn * DEM_NBR, sizeof *s->nbr);
	FC_CHECK(s->node && s->node_u && s->nbr, FC_ERR_NOMEM, "out of memory");
	fc_sphere_fibonacci(nn, s->node_u);
	for (int k = 0; k < nn; k++) {
		double r = s->sphere ? s->radius :
		                       fc_radial_lut_eval(s->lut, s->node_u[k], NULL);
		s->node[k] = fc_v3_scale(s->node_u[k], r);
	}
	/* nearest neighbours by angle; the lattice is ordered in z, so only
	 * a band of indices needs looking at */
	int band = (int)(8 * sqrt((double)nn)) + 16;
	for (int k = 0; k < nn; k++) {
		double best[DEM_NBR];
		int bi[DEM_NBR];
		for (int j = 0; j < DEM_NBR; j++) {
			best[j] = -2;
			bi[j] = k;
		}
		int lo = k - band < 0 ? 0 : k - band;
		int hi = k + band >= nn ? nn - 1 : k + band;
		for (int j = lo; j <= hi; j++) {
			if (j == k)
				continue;
			double c = fc_v3_dot(s->node_u[k], s->node_u[j]);
			if (c <= best[DEM_NBR - 1])
				continue;
			int p = DEM_NBR - 1;
			while (p > 0 && best[p - 1] < c) {
				best[p] = best[p - 1];
				bi[p] = bi[p - 1];
				p--;
			}
			best[p] = c;
			bi[p] = j;
		}
		memcpy(s->nbr + (size_t)k * DEM_NBR, bi, sizeof bi);
	}
	return FC_OK;
}

/* The projector that fits contact surfaces, made once. */
static fc_status ensure_projector(fc_dem *d)
{
	if (d->proj)
		return FC_OK;
	int nd = 6 * fc_sh_count(d->o.sh_degree);
	FC_TRY(fc_sh_projector_create(d->o.sh_degree, nd, &d->proj));
	return FC_OK;
}

/* Build the template of mesh m into s; reentrant once the projector
 * exists. */
static fc_status build_template(const fc_dem *d, const fc_mesh *m,
                                const char *name, dem_shape *s)
{
	memset(s, 0, sizeof *s);
	FC_TRY(fc_mesh_require_closed(m, name));
	fc_mass_props mp;
	FC_TRY(fc_mesh_mass_props(m, &mp));
	FC_CHECK(mp.volume > 0, FC_ERR_ARG, "%s: volume is not positive", name);
	double ev[3];
	fc_mat3 fr;
	fc_m3_sym_eigen(&mp.inertia, ev, &fr);
	s->q_mesh = fc_quat_from_mat3(&fr);
	s->c_mesh = mp.centroid;
	s->volume = mp.volume;
	s->area = mp.area;
	s->inertia = fc_v3(ev[0], ev[1], ev[2]);
	s->r_eq = cbrt(3.0 * mp.volume / (4.0 * FC_PI));
	/* the mesh in the body frame: x_b = F^T (x - c) */
	fc_mesh *b;
	FC_TRY(fc_mesh_copy(m, &b));
	double rmax = 0;
	for (int i = 0; i < b->nv; i++) {
		b->v[i] = fc_m3_tmul_v(&fr, fc_v3_sub(b->v[i], mp.centroid));
		rmax = fmax(rmax, fc_v3_norm(b->v[i]));
	}
	fc_status st = FC_OK;
	fc_shape *sh = NULL;
	double *r = fc_malloc((size_t)d->proj->n, sizeof *r);
	st = r ? fc_shape_signature(b, fc_v3(0, 0, 0), d->proj->dirs, d->proj->n,
	                            r, name) :
	         FC_FAIL(FC_ERR_NOMEM, "out of memory");
	if (st == FC_OK)
		st = fc_shape_create(d->o.sh_degree, &sh);
	if (st == FC_OK) {
		fc_sh_projector_apply(d->proj, r, sh->coef);
		st = fc_radial_lut_from_shape(sh, d->o.lut_size, &s->lut);
	}
	fc_shape_destroy(&sh);
	fc_free(r);
	fc_mesh_destroy(&b);
	if (st == FC_OK)
		st = make_nodes(s, d->o.nodes);
	if (st != FC_OK) {
		shape_free(s);
		return st;
	}
	/* bounds that hold for the interpolated surface too */
	s->r_max = 1.002 * fmax(rmax, s->lut->r_max);
	s->r_min = 0.998 * s->lut->r_min;
	return FC_OK;
}

fc_status fc_dem_add_shape(fc_dem *d, const fc_mesh *m, const char *name,
                           int *index)
{
	FC_TRY(ensure_projector(d));
	FC_TRY(grow_shapes(d));
	FC_TRY(build_template(d, m, name, &d->shape[d->nshape]));
	*index = d->nshape++;
	return FC_OK;
}

fc_status fc_dem_add_shapes(fc_dem *d, const fc_mesh *const *m, int n,
                            int *first)
{
	FC_TRY(ensure_projector(d));
	while (d->cap_shape < d->nshape + n)
		FC_TRY(grow_shapes_to(d, d->nshape + n));
	dem_shape *s = d->shape + d->nshape;
	fc_status *st = fc_calloc((size_t)(n ? n : 1), sizeof *st);
	char (*msg)[256] = fc_calloc((size_t)(n ? n : 1), sizeof *msg);
	if (!st || !msg) {
		fc_free(st);
		fc_free(msg);
		return FC_FAIL(FC_ERR_NOMEM, "out of memory");
	}
	/* templates are independent: build them in parallel */
#pragma omp parallel for schedule(dynamic, 1)
	for (int i = 0; i < n; i++) {
		char name[64];
		snprintf(name, sizeof name, "shape %d", i + 1);
		st[i] = build_template(d, m[i], name, &s[i]);
		if (st[i] != FC_OK)
			snprintf(msg[i], sizeof msg[i], "%s", fc_error_message());
	}
	fc_status r = FC_OK;
	for (int i = 0; i < n; i++)
		if (st[i] != FC_OK && r == FC_OK)
			r = FC_FAIL(st[i], "%s", msg[i]);
	if (r != FC_OK) {
		for (int i = 0; i < n; i++)
			if (st[i] == FC_OK)
				shape_free(&s[i]);
	} else {
		*first = d->nshape;
		d->nshape += n;
	}
	fc_free(st);
	fc_free(msg);
	return r;
}

fc_status fc_dem_add_sphere_shape(fc_dem *d, double r, int *index)
{
	FC_CHECK(r > 0, FC_ERR_ARG, "sphere radius %g must be positive", r);
	FC_TRY(grow_shapes(d));
	dem_shape *s = &d->shape[d->nshape];
	memset(s, 0, sizeof *s);
	s->sphere = 1;
	s->radius = r;
	s->q_mesh = fc_quat_identity();
	s->volume = 4.0 / 3.0 * FC_PI * r * r * r;
	s->area = 4.0 * FC_PI * r * r;
	double I = 0.4 * s->volume * r * r;
	s->inertia = fc_v3(I, I, I);
	s->r_eq = s->r_min = s->r_max = r;
	fc_status st = make_nodes(s, d->o.nodes);
	if (st != FC_OK) {
		shape_free(s);
		return st;
	}
	*index = d->nshape++;
	return FC_OK;
}

static fc_status grow_bodies(fc_dem *d)
{
	if (d->n < d->cap)
		return FC_OK;
	int cap = d->cap ? 2 * d->cap : 64;
#define GROW(p)                                                          \
	do {                                                             \
		void *np_ = fc_realloc(d->p, (size_t)cap, sizeof *d->p); \
		FC_CHECK(np_, FC_ERR_NOMEM, "out of memory");            \
		d->p = np_;                                              \
	} while (0)
	GROW(sh);
	GROW(m);
	GROW(inv_i);
	GROW(x);
	GROW(v);
	GROW(L);
	GROW(q);
	GROW(f);
	GROW(tq);
#undef GROW
	d->cap = cap;
	return FC_OK;
}

fc_status fc_dem_add_body(fc_dem *d, int shape, fc_vec3 c, fc_quat q,
                          fc_vec3 v, int *index)
{
	FC_CHECK(shape >= 0 && shape < d->nshape, FC_ERR_ARG, "no shape %d",
	         shape);
	FC_CHECK(isfinite(c.x) && isfinite(c.y) && isfinite(c.z), FC_ERR_ARG,
	         "body position is not finite");
	FC_TRY(grow_bodies(d));
	const dem_shape *s = &d->shape[shape];
	int i = d->n++;
	d->sh[i] = shape;
	d->m[i] = d->o.mat.density * s->volume;
	double rho = d->o.mat.density;
	d->inv_i[i] = fc_v3(1.0 / (rho * s->inertia.x), 1.0 / (rho * s->inertia.y),
	                    1.0 / (rho * s->inertia.z));
	d->x[i] = c;
	d->v[i] = v;
	d->L[i] = fc_v3(0, 0, 0);
	d->q[i] = fc_quat_normalize(fc_quat_mul(q, s->q_mesh));
	d->f[i] = d->tq[i] = fc_v3(0, 0, 0);
	if (index)
		*index = i;
	d->forces_valid = 0;
	return FC_OK;
}

int fc_dem_count(const fc_dem *d) { return d->n; }

fc_vec3 fc_dem_omega(const fc_dem *d, int i)
{
	fc_vec3 lb = fc_quat_rotate_inv(d->q[i], d->L[i]);
	fc_vec3 wb = fc_v3(lb.x * d->inv_i[i].x, lb.y * d->inv_i[i].y,
	                   lb.z * d->inv_i[i].z);
	return fc_quat_rotate(d->q[i], wb);
}

double fc_dem_surface_speed(const fc_dem *d, int i)
{
	return fc_v3_norm(d->v[i]) +
	       fc_v3_norm(fc_dem_omega(d, i)) * d->shape[d->sh[i]].r_max;
}

void fc_dem_get_body(const fc_dem *d, int i, fc_dem_body *b)
{
	const dem_shape *s = &d->shape[d->sh[i]];
	b->shape = d->sh[i];
	b->c = d->x[i];
	b->v = d->v[i];
	b->w = fc_dem_omega(d, i);
	b->q = fc_quat_normalize(fc_quat_mul(d->q[i], fc_quat_conj(s->q_mesh)));
	b->mass = d->m[i];
	b->radius_eq = s->r_eq;
	b->r_max = s->r_max;
}

void fc_dem_set_velocity(fc_dem *d, int i, fc_vec3 v, fc_vec3 w)
{
	d->v[i] = v;
	/* L = R I R^T w */
	fc_vec3 wb = fc_quat_rotate_inv(d->q[i], w);
	fc_vec3 lb = fc_v3(wb.x / d->inv_i[i].x, wb.y / d->inv_i[i].y,
	                   wb.z / d->inv_i[i].z);
	d->L[i] = fc_quat_rotate(d->q[i], lb);
	d->forces_valid = 0;
}

double fc_dem_time(const fc_dem *d, long *steps)
{
	if (steps)
		*steps = d->steps;
	return d->t;
}

void fc_dem_set_gravity(fc_dem *d, double g)
{
	d->g = g;
	d->forces_valid = 0;
}

void fc_dem_set_damping(fc_dem *d, double lambda)
{
	d->damping = lambda;
	d->forces_valid = 0;
}

void fc_dem_set_lid(fc_dem *d, double z)
{
	d->lid_z = z;
	d->forces_valid = 0;
}

double fc_dem_kinetic(const fc_dem *d, double *vmax)
{
	double e = 0, sm = 0;
	for (int i = 0; i < d->n; i++) {
		fc_vec3 w = fc_dem_omega(d, i);
		e += 0.5 * d->m[i] * fc_v3_norm2(d->v[i]) +
		     0.5 * fc_v3_dot(w, d->L[i]);
		sm = fmax(sm, fc_dem_surface_speed(d, i));
	}
	if (vmax)
		*vmax = sm;
	return e;
}

void fc_dem_momentum(const fc_dem *d, fc_vec3 *p, fc_vec3 *l)
{
	fc_vec3 P = fc_v3(0, 0, 0), Lt = fc_v3(0, 0, 0);
	for (int i = 0; i < d->n; i++) {
		fc_vec3 pi = fc_v3_scale(d->v[i], d->m[i]);
		P = fc_v3_add(P, pi);
		Lt = fc_v3_add(Lt, fc_v3_add(d->L[i], fc_v3_cross(d->x[i], pi)));
	}
	*p = P;
	*l = Lt;
}

const fc_dem_contact *fc_dem_contacts(const fc_dem *d, int *n)
{
	*n = d->nout;
	return d->out;
}

/* ---------------------------------------------------------------- time step */

static void estar_gstar(double E1, double n1, double E2, double n2, double *es,
                        double *gs)
{
	*es = 1.0 / ((1 - n1 * n1) / E1 + (1 - n2 * n2) / E2);
	*gs = 1.0 / (2 * (2 - n1) * (1 + n1) / E1 + 2 * (2 - n2) * (1 + n2) / E2);
}

double fc_dem_dt(const fc_dem *d, double *dt_r, double *dt_h)
{
	if (dt_r)
		*dt_r = d->dt_r;
	if (dt_h)
		*dt_h = d->dt_h;
	return d->dt;
}

fc_status fc_dem_choose_dt(fc_dem *d, double v_impact)
{
	FC_CHECK(d->nshape > 0, FC_ERR_ARG, "no shapes: cannot choose a time step");
	const fc_dem_material *m = &d->o.mat;
	double rmin = INFINITY, vmin = INFINITY;
	for (int k = 0; k < d->nshape; k++) {
		rmin = fmin(rmin, d->shape[k].r_eq);
		vmin = fmin(vmin, d->shape[k].volume);
	}
	double G = m->E / (2 * (1 + m->nu));
	d->dt_r = FC_PI * rmin * sqrt(m->density / G) / (0.1631 * m->nu + 0.8766);
	/* Hertz time of the smallest fruit on the stiffest, flattest partner
	 * (a wall: R* = R, m* = m) at the impact speed */
	double es, gs, esf, gsf;
	estar_gstar(m->E, m->nu, m->E_wall, m->nu_wall, &es, &gs);
	estar_gstar(m->E, m->nu, m->E, m->nu, &esf, &gsf);
	es = fmax(es, esf);
	double mass = m->density * vmin, v = fmax(v_impact, 0.1);
	d->dt_h = 2.87 * pow(mass * mass / (rmin * es * es * v), 0.2);
	if (d->o.dt > 0)
		d->dt = d->o.dt;
	else
		d->dt = fmin(0.05 * d->dt_r, d->dt_h / 50.0);
	return FC_OK;
}
