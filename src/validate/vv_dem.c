/* Verification and validation of the DEM. */
#include "validate/validate_impl.h"

#include <math.h>
#include <string.h>
#ifdef FC_HAVE_OPENMP
#include <omp.h>
#endif

#include "dem/dem_impl.h"
#include "fruitcool/dem.h"
#include "fruitcool/study.h"

/* A DEM in a large open bin with one material, no gravity unless asked. */
static fc_status make_dem(double restitution, double mu, double mu_roll,
                          fc_dem **out)
{
	fc_package *pkg;
	FC_TRY(fc_package_create_preset("bin", &pkg));
	fc_dem_opts o = fc_dem_opts_default();
	o.mat.restitution = restitution;
	o.mat.mu_ff = o.mat.mu_fw = mu;
	o.mat.mu_roll = mu_roll;
	fc_status st = fc_dem_create(&o, pkg, out);
	fc_package_destroy(&pkg);
	return st;
}

/* Reference for the damped Hertz law of the DEM: the normal-impact ODE
 * m* d'' = -(kn d - gn v) (force >= 0), integrated with RK4 at 1e5 steps per
 * contact. Returns the contact duration and the restitution. */
static void hertz_ode(double Es, double Rs, double ms, double e, double v0,
                      double *tc, double *rest)
{
	double le = log(e), beta = le / sqrt(le * le + FC_PI * FC_PI);
	double tc0 = 2.868 * pow(ms * ms / (Rs * Es * Es * v0), 0.2);
	double h = tc0 / 1e5, t = 0, x = 0, v = v0; /* x: overlap, v = dx/dt */
	for (int it = 0; it < 10000000; it++) {
		double k[4][2], xs = x, vs = v;
		for (int s = 0; s < 4; s++) {
			double xx = xs > 0 ? xs : 0;
			double sq = sqrt(Rs * xx);
			double kn = 4.0 / 3.0 * Es * sq, Sn = 2 * Es * sq;
			double gn = -2 * sqrt(5.0 / 6.0) * beta * sqrt(Sn * ms);
			double F = kn * xx + gn * vs;
			if (F < 0)
				F = 0;
			k[s][0] = vs;
			k[s][1] = -F / ms;
			double c = s < 2 ? 0.5 : 1.0;
			xs = x + c * h * k[s][0];
			vs = v + c * h * k[s][1];
		}
		x += h / 6 * (k[0][0] + 2 * k[1][0] + 2 * k[2][0] + k[3][0]);
		v += h / 6 * (k[0][1] + 2 * k[1][1] + 2 * k[2][1] + k[3][1]);
		t += h;
		if (x < 0 && v < 0)
			break;
	}
	*tc = t;
	*rest = -v / v0;
}

/* Two spheres meeting head on: measure contact duration and restitution. */
static fc_status collide(double e, double vrel, double *tc, double *rest,
                         double *tc_ref, double *rest_ref, double *tc_hertz)
{
	fc_dem *d;
	FC_TRY(make_dem(e, 0.0, 0.0, &d));
	fc_dem_set_gravity(d, 0);
	const double R = 0.0375;
	int k;
	fc_status st = FC_OK;
	FC_TRY_GOTO(st, fc_dem_add_sphere_shape(d, R, &k), done);
	FC_TRY_GOTO(st, fc_dem_add_body(d, k, fc_v3(0.5, 0.5, 0.4), fc_quat_identity(),
	                                fc_v3(0.5 * vrel, 0, 0), NULL),
	            done);
	FC_TRY_GOTO(st, fc_dem_add_body(d, k, fc_v3(0.5 + 2 * R + 1e-4, 0.5, 0.4),
	                                fc_quat_identity(), fc_v3(-0.5 * vrel, 0, 0),
	                                NULL),
	            done);
	FC_TRY_GOTO(st, fc_dem_choose_dt(d, vrel), done);
	const fc_dem_material *m = &d->o.mat;
	double Es = 1.0 / (2 * (1 - m->nu * m->nu) / m->E);
	double Rs = 0.5 * R, ms = 0.5 * d->m[0];
	/* fine steps: the reference is the law, not the integrator */
	d->dt = 2.868 * pow(ms * ms / (Rs * Es * Es * vrel), 0.2) / 400;
	double t_in = -1, t_out = -1;
	for (int s = 0; s < 200000 && t_out < 0; s++) {
		FC_TRY_GOTO(st, fc_dem_step(d, 1), done);
		int nc;
		fc_dem_contacts(d, &nc);
		if (nc && t_in < 0)
			t_in = d->t - 0.5 * d->dt;
		if (!nc && t_in >= 0)
			t_out = d->t - 0.5 * d->dt;
	}
	FC_CHECK_GOTO(st, t_out > 0, FC_ERR_INTERNAL, done,
	              "the spheres did not separate");
	*tc = t_out - t_in;
	*rest = (d->v[1].x - d->v[0].x) / vrel;
	hertz_ode(Es, Rs, ms, e, vrel, tc_ref, rest_ref);
	*tc_hertz = 2.868 * pow(ms * ms / (Rs * Es * Es * vrel), 0.2);
done:
	fc_dem_destroy(&d);
	return st;
}

fc_status fc_vv_dem_hertz(fc_vv_report *r, const fc_vv_opts *o)
{
	(void)o;
	double tc, e, tcr, er, tch;
	/* elastic: duration against Hertz's closed form, restitution 1 */
	FC_TRY(collide(1.0, 1.0, &tc, &e, &tcr, &er, &tch));
	fc_vv_check(r, "elastic_duration[ms]", 1e3 * tc, 1e3 * tch, 0.02, FC_VV_REL);
	fc_vv_check(r, "elastic_restitution", e, 1.0, 0.02, FC_VV_REL);
	/* damped (e = 0.65): against the same law solved to 1e-5 */
	FC_TRY(collide(0.65, 1.0, &tc, &e, &tcr, &er, &tch));
	fc_vv_check(r, "damped_duration[ms]", 1e3 * tc, 1e3 * tcr, 0.02, FC_VV_REL);
	fc_vv_check(r, "damped_restitution", e, er, 0.02, FC_VV_REL);
	/* the law's restitution is close to, not equal to, the nominal e */
	fc_vv_check(r, "damped_restitution_vs_nominal", e, 0.65, 0.1, FC_VV_REL);
	return FC_OK;
}

fc_status fc_vv_dem_rest(fc_vv_report *r, const fc_vv_opts *o)
{
	(void)o;
	fc_dem *d;
	FC_TRY(make_dem(0.5, 0.4, 0.0, &d));
	const double R = 0.0375;
	int k;
	fc_status st = FC_OK;
	FC_TRY_GOTO(st, fc_dem_add_sphere_shape(d, R, &k), done);
	double floor_z = d->pkg->lo.z + d->pkg->board;
	FC_TRY_GOTO(st, fc_dem_add_body(d, k, fc_v3(0.6, 0.5, floor_z + R + 0.005),
	                                fc_quat_identity(), fc_v3(0, 0, 0), NULL),
	            done);
	FC_TRY_GOTO(st, fc_dem_choose_dt(d, 0.5), done);
	FC_TRY_GOTO(st, fc_dem_step(d, (int)(1.0 / d->dt)), done);
	const fc_dem_material *m = &d->o.mat;
	double Es = 1.0 / ((1 - m->nu * m->nu) / m->E +
	                   (1 - m->nu_wall * m->nu_wall) / m->E_wall);
	double W = d->m[0] * d->g;
	double delta = pow(3 * W / (4 * Es * sqrt(R)), 2.0 / 3.0);
	double got = floor_z + R - d->x[0].z;
	fc_vv_check(r, "rest_overlap[mm]", 1e3 * got, 1e3 * delta, 0.01, FC_VV_REL);
done:
	fc_dem_destroy(&d);
	return st;
}

/* ---------------------------------------------------------------- free rotation */

fc_status fc_vv_dem_rotation(fc_vv_report *r, const fc_vv_opts *o)
{
	(void)o;
	fc_dem *d;
	FC_TRY(make_dem(0.5, 0.4, 0.0, &d));
	fc_dem_set_gravity(d, 0);
	/* an asymmetric body: an ellipsoid 90 x 76 x 60 mm */
	fc_mesh *m;
	fc_status st = fc_icosphere(4, &m);
	if (st != FC_OK) {
		fc_dem_destroy(&d);
		return st;
	}
	for (int i = 0; i < m->nv; i++)
		m->v[i] = fc_v3(0.045 * m->v[i].x, 0.038 * m->v[i].y, 0.030 * m->v[i].z);
	int k;
	FC_TRY_GOTO(st, fc_dem_add_shape(d, m, "ellipsoid", &k), done);
	FC_TRY_GOTO(st, fc_dem_add_body(d, k, fc_v3(0.6, 0.5, 0.4),
	                                fc_quat_from_axis_angle(fc_v3(1, 2, 3), 0.4),
	                                fc_v3(0, 0, 0), NULL),
	            done);
	/* spin mostly about the unstable middle axis: a tumbling motion */
	fc_dem_set_velocity(d, 0, fc_v3(0, 0, 0), fc_v3(0.3, 5.0, 0.2));
	d->dt = 1e-4;
	double e0 = fc_dem_kinetic(d, NULL);
	fc_vec3 p0, l0;
	fc_dem_momentum(d, &p0, &l0);
	double emax = 0;
	for (int s = 0; s < 100; s++) {
		FC_TRY_GOTO(st, fc_dem_step(d, 1000), done);
		emax = fmax(emax, fabs(fc_dem_kinetic(d, NULL) - e0) / e0);
	}
	fc_vec3 p1, l1;
	fc_dem_momentum(d, &p1, &l1);
	fc_vv_check(r, "energy_drift_max", emax, 1e-6, 0, FC_VV_MAX);
	fc_vv_check(r, "angular_momentum_drift",
	            fc_v3_norm(fc_v3_sub(l1, l0)) / fc_v3_norm(l0), 1e-6, 0,
	            FC_VV_MAX);
	/* the body did tumble: its orientation changed a lot */
	fc_vec3 ax = fc_quat_rotate(d->q[0], fc_v3(0, 1, 0));
	fc_vv_check(r, "tumbling_axis_excursion", fabs(ax.y), 0.999, 0, FC_VV_MAX);
done:
	fc_mesh_destroy(&m);
	fc_dem_destroy(&d);
	return st;
}

/* ---------------------------------------------------------------- level set */

/* Exact distance from x to the surface of body b (star-shaped, smooth
 * radial function): project the foot point tangentially to convergence. */
static double exact_distance(const fc_dem *d, int b, fc_vec3 x, fc_vec3 *nrm)
{
	const dem_shape *s = &d->shape[d->sh[b]];
	fc_vec3 xb = fc_quat_rotate_inv(d->q[b], fc_v3_sub(x, d->x[b]));
	fc_vec3 v = fc_v3_normalize(xb), y = v, n = v;
	for (int it = 0; it < 200; it++) {
		fc_vec3 g;
		double rr = fc_radial_lut_eval(s->lut, v, &g);
		y = fc_v3_scale(v, rr);
		g = fc_v3_scale(g, 1.0 / rr);
		n = fc_v3_normalize(fc_v3_sub(v, g));
		fc_vec3 dv = fc_v3_sub(xb, y);
		fc_vec3 tan = fc_v3_axpy(dv, -fc_v3_dot(dv, n), n);
		if (fc_v3_norm(tan) < 1e-12)
			break;
		v = fc_v3_normalize(fc_v3_axpy(v, 0.7 / rr, tan));
	}
	if (nrm)
		*nrm = fc_quat_rotate(d->q[b], n);
	return fc_v3_norm(fc_v3_sub(xb, y));
}

/* Brute-force deepest point of a inside b: dense surface sampling of a,
 * exact distances to b, then a local pattern search. */
static double brute_depth(const fc_dem *d, int a, int b, fc_vec3 *n)
{
	const dem_shape *sa = &d->shape[d->sh[a]];
	const int N = 200000;
	const double ga = FC_PI * (3.0 - sqrt(5.0));
	fc_vec3 e = fc_quat_rotate_inv(d->q[a], fc_v3_normalize(
		fc_v3_sub(d->x[b], d->x[a])));
	double best = -1;
	fc_vec3 bu = e;
	for (int i = 0; i < N; i++) {
		double z = 1.0 - (2.0 * i + 1.0) / N, w = sqrt(fmax(0, 1 - z * z));
		fc_vec3 u = fc_v3(w * cos(ga * i), w * sin(ga * i), z);
		if (fc_v3_dot(u, e) < 0.7)
			continue;
		fc_vec3 x = fc_v3_add(d->x[a], fc_quat_rotate(d->q[a], fc_v3_scale(
			u, fc_radial_lut_eval(sa->lut, u, NULL))));
		if (!fc_dem_inside_body(d, b, x))
			continue;
		double dist = exact_distance(d, b, x, NULL);
		if (dist > best) {
			best = dist;
			bu = u;
		}
	}
	/* local pattern search around the best sample */
	double step = 0.003;
	fc_vec3 t1 = fc_v3_normalize(fc_v3_cross(bu, fabs(bu.x) < 0.9 ?
	                                              fc_v3(1, 0, 0) : fc_v3(0, 1, 0)));
	for (int it = 0; it < 200 && step > 1e-9; it++) {
		fc_vec3 t2 = fc_v3_cross(bu, t1);
		int moved = 0;
		const double di[4][2] = {{1, 0}, {-1, 0}, {0, 1}, {0, -1}};
		for (int k = 0; k < 4; k++) {
			fc_vec3 u = fc_v3_normalize(fc_v3_add(
				bu, fc_v3_add(fc_v3_scale(t1, step * di[k][0]),
				              fc_v3_scale(t2, step * di[k][1]))));
			fc_vec3 x = fc_v3_add(d->x[a], fc_quat_rotate(d->q[a], fc_v3_scale(
				u, fc_radial_lut_eval(sa->lut, u, NULL))));
			if (!fc_dem_inside_body(d, b, x))
				continue;
			double dist = exact_distance(d, b, x, NULL);
			if (dist > best) {
				best = dist;
				bu = u;
				moved = 1;
				break;
			}
		}
		if (!moved)
			step *= 0.5;
		t1 = fc_v3_normalize(fc_v3_axpy(t1, -fc_v3_dot(t1, bu), bu));
	}
	fc_vec3 x = fc_v3_add(d->x[a], fc_quat_rotate(d->q[a], fc_v3_scale(
		bu, fc_radial_lut_eval(sa->lut, bu, NULL))));
	exact_distance(d, b, x, n);
	return best;
}

fc_status fc_vv_dem_levelset(fc_vv_report *r, const fc_vv_opts *o)
{
	(void)o;
	fc_shape_model *model;
	FC_TRY(fc_shape_model_load("braeburn", &model));
	fc_dem *d = NULL;
	fc_status st = make_dem(0.5, 0.4, 0.0, &d);
	const int npair = 12;
	double emean = 0, emax = 0, amax = 0;
	fc_rng g;
	fc_rng_init(&g, 99, 0);
	for (int p = 0; p < npair && st == FC_OK; p++) {
		fc_mesh *ma = NULL, *mb = NULL;
		st = fc_shape_model_sample(model, 7, (uint64_t)(2 * p), 4, NULL, &ma,
		                           NULL, NULL);
		if (st == FC_OK)
			st = fc_shape_model_sample(model, 7, (uint64_t)(2 * p + 1), 4,
			                           NULL, &mb, NULL, NULL);
		int ka = 0, kb = 0, ia = 0, ib = 0;
		if (st == FC_OK) {
			fc_mass_props mp;
			fc_mesh_mass_props(ma, &mp);
			fc_mesh_transform(ma, 1, fc_quat_identity(), fc_v3_scale(mp.centroid, -1));
			fc_mesh_mass_props(mb, &mp);
			fc_mesh_transform(mb, 1, fc_quat_identity(), fc_v3_scale(mp.centroid, -1));
			st = fc_dem_add_shape(d, ma, "a", &ka);
		}
		if (st == FC_OK)
			st = fc_dem_add_shape(d, mb, "b", &kb);
		fc_quat qa = fc_quat_random(fc_rng_uniform(&g), fc_rng_uniform(&g),
		                            fc_rng_uniform(&g));
		fc_quat qb = fc_quat_random(fc_rng_uniform(&g), fc_rng_uniform(&g),
		                            fc_rng_uniform(&g));
		fc_vec3 dir = fc_quat_rotate(qa, fc_v3(0, 0, 1));
		if (st == FC_OK)
			st = fc_dem_add_body(d, ka, fc_v3(0.6, 0.5, 0.4), qa, fc_v3(0, 0, 0),
			                     &ia);
		if (st == FC_OK)
			st = fc_dem_add_body(d, kb, fc_v3_axpy(fc_v3(0.6, 0.5, 0.4), 0.2, dir),
			                     qb, fc_v3(0, 0, 0), &ib);
		fc_mesh_destroy(&ma);
		fc_mesh_destroy(&mb);
		if (st != FC_OK)
			break;
		/* bring b towards a along dir until the overlap is ~1.5 mm */
		double lo = 0.0, hi = 0.2, target = 0.0015 * (0.5 + fc_rng_uniform(&g));
		for (int it = 0; it < 60; it++) {
			double mid = 0.5 * (lo + hi), dep;
			fc_vec3 nn, xx;
			d->x[ib] = fc_v3_axpy(d->x[ia], mid, dir);
			fc_dem_pair_geometry(d, ia, ib, &dep, &nn, &xx);
			if (dep > target)
				lo = mid;
			else
				hi = mid;
		}
		d->x[ib] = fc_v3_axpy(d->x[ia], 0.5 * (lo + hi), dir);
		double dep;
		fc_vec3 nn, xx, nref;
		fc_dem_pair_geometry(d, ia, ib, &dep, &nn, &xx);
		/* the overlap is symmetric: the deepest point of a in b */
		double ref = brute_depth(d, ia, ib, &nref);
		double err = fabs(dep - ref) / ref;
		double ang = acos(fmin(1.0, fabs(fc_v3_dot(nn, nref)))) * 180 / FC_PI;
		emean += err / npair;
		emax = fmax(emax, err);
		amax = fmax(amax, ang);
		if (o && o->verbose) {
			dem_contact cc[DEM_MAX_ZONES];
			int kk = fc_dem_pair_contacts(d, &d->scr[0], ia, ib, NULL, 0, 1, cc);
			fc_log(FC_LOG_INFO, "pair %d: depth %.4f mm, reference %.4f mm, "
			                    "normal %.3f deg, %d zones", p, 1e3 * dep, 1e3 * ref, ang, kk);
			for (int z = 0; z < kk; z++)
				fc_log(FC_LOG_INFO, "   zone %d depth %.4f w %.3f", z, 1e3 * cc[z].depth, cc[z].w);
		}
		d->n = 0; /* next pair */
	}
	if (st == FC_OK) {
		fc_vv_check(r, "depth_error_mean", emean, 0.01, 0, FC_VV_MAX);
		fc_vv_check(r, "depth_error_max", emax, 0.01, 0, FC_VV_MAX);
		fc_vv_check(r, "normal_error_max[deg]", amax, 1.0, 0, FC_VV_MAX);
	}
	fc_dem_destroy(&d);
	fc_shape_model_destroy(&model);
	return st;
}

/* ---------------------------------------------------------------- physical checks */

/* A DEM of the Braeburn shapes in a package preset. */
static fc_status fruit_dem(const char *preset, int nshape, fc_dem **out,
                           fc_shape_model **model)
{
	*out = NULL;
	FC_TRY(fc_shape_model_load("braeburn", model));
	fc_package *pkg;
	FC_TRY(fc_package_create_preset(preset, &pkg));
	fc_dem_opts o = fc_dem_opts_default();
	fc_status st = fc_dem_create(&o, pkg, out);
	fc_package_destroy(&pkg);
	for (int i = 0; i < nshape && st == FC_OK; i++) {
		fc_mesh *m = NULL;
		fc_shape_metrics mt;
		st = fc_shape_model_sample(*model, 3, (uint64_t)i, 4, NULL, &m, &mt,
		                           NULL);
		if (st == FC_OK) {
			fc_mesh_transform(m, 1, fc_quat_identity(),
			                  fc_v3_scale(mt.centroid, -1));
			int k;
			st = fc_dem_add_shape(*out, m, "apple", &k);
		}
		fc_mesh_destroy(&m);
	}
	return st;
}

/* Lowest point of the placed database mesh of body i. */
static double mesh_low(const fc_dem *d, int i, const fc_mesh *m)
{
	fc_dem_body b;
	fc_dem_get_body(d, i, &b);
	double lo = INFINITY;
	for (int k = 0; k < m->nv; k++)
		lo = fmin(lo, b.c.z + fc_quat_rotate(b.q, m->v[k]).z);
	return lo;
}

fc_status fc_vv_dem_rest_apple(fc_vv_report *r, const fc_vv_opts *o)
{
	(void)o;
	const int N = 4;
	fc_shape_model *model = NULL;
	fc_dem *d = NULL;
	fc_status st = fruit_dem("bin", 0, &d, &model);
	double worst_h = 0, worst_back = 0;
	fc_rng g;
	fc_rng_init(&g, 5, 0);
	for (int i = 0; i < N && st == FC_OK; i++) {
		fc_mesh *m = NULL;
		fc_shape_metrics mt;
		st = fc_shape_model_sample(model, 11, (uint64_t)i, 4, NULL, &m, &mt, NULL);
		if (st != FC_OK)
			break;
		fc_mesh_transform(m, 1, fc_quat_identity(), fc_v3_scale(mt.centroid, -1));
		int k = 0;
		st = fc_dem_add_shape(d, m, "apple", &k);
		d->n = 0;
		d->t = 0;
		d->steps = 0;
		double floor_z = d->pkg->lo.z + d->pkg->board;
		fc_quat q = fc_quat_random(fc_rng_uniform(&g), fc_rng_uniform(&g),
		                           fc_rng_uniform(&g));
		if (st == FC_OK)
			st = fc_dem_add_body(d, k, fc_v3(0.6, 0.5, floor_z + 0.1), q,
			                     fc_v3(0, 0, 0), NULL);
		if (st == FC_OK)
			st = fc_dem_choose_dt(d, 1.5);
		int settled = 0;
		if (st == FC_OK)
			st = fc_dem_settle(d, &settled);
		if (st == FC_OK && !settled)
			st = FC_FAIL(FC_ERR_INTERNAL, "apple %d did not come to rest", i);
		if (st == FC_OK) {
			/* the mesh touches the floor: its lowest point is at the floor
			 * (within the Hertz overlap and the smooth contact surface) */
			worst_h = fmax(worst_h, fabs(mesh_low(d, 0, m) - floor_z));
			/* stable: tilted by 4 degrees it comes back to rest at the
			 * same height */
			double z0 = d->x[0].z;
			fc_vec3 ax = fc_v3_normalize(fc_v3(fc_rng_uniform(&g) - 0.5,
			                                   fc_rng_uniform(&g) - 0.5, 0));
			fc_quat tilt = fc_quat_from_axis_angle(ax, 4 * FC_PI / 180);
			d->q[0] = fc_quat_normalize(fc_quat_mul(tilt, d->q[0]));
			d->x[0].z += 0.002;
			d->forces_valid = 0;
			d->nc = 0;
			st = fc_dem_settle(d, &settled);
			if (st == FC_OK)
				worst_back = fmax(worst_back, fabs(d->x[0].z - z0));
		}
		fc_mesh_destroy(&m);
	}
	if (st == FC_OK) {
		fc_vv_check(r, "lowest_point_above_floor[mm]", 1e3 * worst_h, 0.5, 0,
		            FC_VV_MAX);
		fc_vv_check(r, "height_after_tilt_change[mm]", 1e3 * worst_back, 0.5, 0,
		            FC_VV_MAX);
	}
	fc_dem_destroy(&d);
	fc_shape_model_destroy(&model);
	return st;
}

/* How far the placed meshes reach behind the inner faces of the walls:
 * into board (`pen`) and, over the vent holes, bulging into the hole
 * (`bulge`); and how many centres lie outside the inner box. */
static void wall_reach(const fc_dem *d, const fc_mesh *const *mesh, double *pen,
                       double *bulge, int *outside)
{
	*pen = *bulge = 0;
	*outside = 0;
	fc_vec3 lo, hi;
	fc_package_inner(d->pkg, &lo, &hi);
	for (int i = 0; i < d->n; i++) {
		fc_dem_body b;
		fc_dem_get_body(d, i, &b);
		if (b.c.x < lo.x || b.c.x > hi.x || b.c.y < lo.y || b.c.y > hi.y ||
		    b.c.z < lo.z)
			(*outside)++;
		const fc_mesh *m = mesh[b.shape];
		for (int k = 0; k < m->nv; k++) {
			fc_vec3 x = fc_v3_add(b.c, fc_quat_rotate(b.q, m->v[k]));
			for (int w = 0; w < FC_WALL_COUNT; w++) {
				const fc_wall *wl = &d->pkg->wall[w];
				if (!wl->present)
					continue;
				double u, v, dd;
				fc_wall_local(wl, x, &u, &v, &dd);
				if (dd <= 0)
					continue;
				if (fc_wall_in_hole(wl, u, v))
					*bulge = fmax(*bulge, dd);
				else
					*pen = fmax(*pen, dd);
			}
		}
	}
}

fc_status fc_vv_dem_containment(fc_vv_report *r, const fc_vv_opts *o)
{
	(void)o;
	const int NS = 10;
	fc_shape_model *model = NULL;
	fc_dem *d = NULL;
	fc_mesh *mesh[10] = {0};
	fc_status st = fruit_dem("supervent", 0, &d, &model);
	for (int i = 0; i < NS && st == FC_OK; i++) {
		fc_shape_metrics mt;
		st = fc_shape_model_sample(model, 3, (uint64_t)i, 4, NULL, &mesh[i], &mt,
		                           NULL);
		if (st == FC_OK) {
			fc_mesh_transform(mesh[i], 1, fc_quat_identity(),
			                  fc_v3_scale(mt.centroid, -1));
			int k;
			st = fc_dem_add_shape(d, mesh[i], "apple", &k);
		}
	}
	/* a gravity fill of 30 apples */
	fc_fill_opts fo = {30, 4, 0};
	fc_fill_stats fs;
	if (st == FC_OK)
		st = fc_dem_fill(d, &fo, &fs);
	int out1 = 0, out2 = 0;
	double pen1 = 0, pen2 = 0, bul1 = 0, bul2 = 0;
	if (st == FC_OK)
		wall_reach(d, (const fc_mesh *const *)mesh, &pen1, &bul1, &out1);
	/* a fast throw at the vents: 5 m/s into the x- wall at the bottom
	 * slots, then rest */
	if (st == FC_OK) {
		d->n = 0;
		d->t = 0;
		d->steps = 0;
		d->nc = 0;
		const fc_hole *h = &d->pkg->wall[FC_WALL_XLO].holes[0];
		st = fc_dem_add_body(d, 0, fc_v3(0.1, h->u, h->v + 0.040),
		                     fc_quat_identity(), fc_v3(-5.0, 0, 0), NULL);
		if (st == FC_OK)
			st = fc_dem_choose_dt(d, 5.0);
		int settled = 0;
		if (st == FC_OK)
			st = fc_dem_settle(d, &settled);
		if (st == FC_OK)
			wall_reach(d, (const fc_mesh *const *)mesh, &pen2, &bul2, &out2);
	}
	if (st == FC_OK) {
		/* at rest the fruit press into the board by the Hertz overlap
		 * (~0.3 mm) and bulge into a 10 mm slot by ~0.3 mm; neither may
		 * reach through the 5 mm board */
		double t = d->pkg->board;
		fc_vv_check(r, "fill_fruit_outside", out1, 0, 0, FC_VV_ABS);
		fc_vv_check(r, "fill_into_board[mm]", 1e3 * pen1, 1.0, 0, FC_VV_MAX);
		fc_vv_check(r, "fill_into_vents[mm]", 1e3 * bul1, 1e3 * t, 0, FC_VV_MAX);
		fc_vv_check(r, "throw_fruit_outside", out2, 0, 0, FC_VV_ABS);
		fc_vv_check(r, "throw_into_board[mm]", 1e3 * pen2, 1.0, 0, FC_VV_MAX);
		fc_vv_check(r, "throw_into_vents[mm]", 1e3 * bul2, 1e3 * t, 0, FC_VV_MAX);
	}
	for (int i = 0; i < NS; i++)
		fc_mesh_destroy(&mesh[i]);
	fc_dem_destroy(&d);
	fc_shape_model_destroy(&model);
	return st;
}

fc_status fc_vv_dem_reproducible(fc_vv_report *r, const fc_vv_opts *o)
{
	(void)o;
	fc_vec3 pos[2][25];
	fc_quat q[2][25];
	fc_status st = FC_OK;
	for (int run = 0; run < 2 && st == FC_OK; run++) {
#ifdef FC_HAVE_OPENMP
		int nt = omp_get_max_threads();
		omp_set_num_threads(run ? 1 : (nt > 1 ? nt : 2));
#endif
		fc_shape_model *model = NULL;
		fc_dem *d = NULL;
		st = fruit_dem("supervent", 8, &d, &model);
		fc_fill_opts fo = {25, 9, 0};
		fc_fill_stats fs;
		if (st == FC_OK) {
			d->o.t_max = 1.0;
			st = fc_dem_fill(d, &fo, &fs);
		}
		for (int i = 0; i < 25 && st == FC_OK; i++) {
			pos[run][i] = d->x[i];
			q[run][i] = d->q[i];
		}
		fc_dem_destroy(&d);
		fc_shape_model_destroy(&model);
#ifdef FC_HAVE_OPENMP
		omp_set_num_threads(nt);
#endif
	}
	if (st == FC_OK) {
		int same = !memcmp(pos[0], pos[1], sizeof pos[0]) &&
		           !memcmp(q[0], q[1], sizeof q[0]);
		fc_vv_check(r, "same_seed_threads_identical", same, 1, 0, FC_VV_ABS);
	}
	return st;
}
