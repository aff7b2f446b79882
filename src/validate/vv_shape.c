/* Verification and validation of the shape module. */
#include "validate/validate_impl.h"

#include <math.h>
#include <string.h>

/* ---------------------------------------------------------------- shape-fit */

static double ell_r(fc_vec3 u, double a, double b, double c)
{
	return 1.0 / sqrt(u.x * u.x / (a * a) + u.y * u.y / (b * b) +
	                  u.z * u.z / (c * c));
}

/* Max |r_fit - r_ref| over 5000 directions. */
static double max_radius_error(const fc_shape *fit, const fc_shape *ref,
                               const double *abc)
{
	enum { N = 5000 };
	double emax = 0;
	const double ga = FC_PI * (3.0 - sqrt(5.0));
	for (int i = 0; i < N; i++) {
		/* an offset lattice: not the directions used by the fit */
		double z = 1.0 - (2.0 * i + 1.0) / N, w = sqrt(1 - z * z);
		fc_vec3 u = fc_v3(w * cos(ga * i + 0.5), w * sin(ga * i + 0.5), z);
		double r = ref ? fc_shape_radius(ref, u) :
		                 ell_r(u, abc[0], abc[1], abc[2]);
		emax = fmax(emax, fabs(fc_shape_radius(fit, u) - r));
	}
	return emax;
}

fc_status fc_vv_shape_fit(fc_vv_report *r, const fc_vv_opts *o)
{
	(void)o;
	fc_shape_fit_opts fo = fc_shape_fit_opts_default();
	fo.orient = FC_ORIENT_NONE;
	fo.keep_origin = 1;
	/* A known spherical-harmonic body, degree 6, meshed finely. */
	fc_shape *body, *fit = NULL;
	FC_TRY(fc_shape_create(6, &body));
	body->coef[0] = 0.038 * sqrt(4 * FC_PI);
	body->coef[fc_sh_index(2, 0)] = -0.004;
	body->coef[fc_sh_index(2, 2)] = 0.002;
	body->coef[fc_sh_index(3, -1)] = 0.0015;
	body->coef[fc_sh_index(4, 3)] = -0.001;
	body->coef[fc_sh_index(5, 0)] = 0.0008;
	body->coef[fc_sh_index(6, -5)] = 0.0006;
	fc_mesh *m = NULL;
	fc_status st = FC_OK;
	double lo, hi;
	FC_TRY_GOTO(st, fc_shape_mesh(body, 6, &m), done);
	FC_TRY_GOTO(st, fc_shape_fit_mesh(m, &fo, "sh-body", &fit, NULL), done);
	fc_shape_radius_range(body, &lo, &hi);
	fc_vv_check(r, "sh_body_volume", fc_shape_volume(fit),
	            fc_shape_volume(body), 1e-3, FC_VV_REL);
	fc_vv_check(r, "sh_body_radius_err/r_max",
	            max_radius_error(fit, body, NULL) / hi, 0.005, 0, FC_VV_MAX);
	fc_shape_destroy(&fit);
	fc_mesh_destroy(&m);

	/* An ellipsoid 84 x 76 x 66 mm. */
	const double abc[3] = {0.042, 0.038, 0.033};
	FC_TRY_GOTO(st, fc_icosphere(6, &m), done);
	for (int i = 0; i < m->nv; i++)
		m->v[i] = fc_v3(abc[0] * m->v[i].x, abc[1] * m->v[i].y,
		                abc[2] * m->v[i].z);
	fo.keep_origin = 0;
	FC_TRY_GOTO(st, fc_shape_fit_mesh(m, &fo, "ellipsoid", &fit, NULL), done);
	fc_vv_check(r, "ellipsoid_volume", fc_shape_volume(fit),
	            4.0 / 3.0 * FC_PI * abc[0] * abc[1] * abc[2], 1e-3,
	            FC_VV_REL);
	fc_vv_check(r, "ellipsoid_radius_err/r_max",
	            max_radius_error(fit, NULL, abc) / abc[0], 0.005, 0,
	            FC_VV_MAX);
done:
	fc_shape_destroy(&fit);
	fc_shape_destroy(&body);
	fc_mesh_destroy(&m);
	return st;
}

/* ---------------------------------------------------------------- shape-population */

static fc_status sample_many(const fc_shape_model *m, int n, uint64_t seed,
                             fc_shape_metrics *mt, fc_sample_stats *ss)
{
	fc_status st = FC_OK;
	fc_sample_stats *per = fc_calloc((size_t)n, sizeof *per);
	fc_status *sts = fc_calloc((size_t)n, sizeof *sts);
	if (!per || !sts) {
		fc_free(per);
		fc_free(sts);
		return FC_FAIL(FC_ERR_NOMEM, "out of memory");
	}
#pragma omp parallel for schedule(dynamic, 4)
	for (int i = 0; i < n; i++) {
		fc_mesh *mesh = NULL;
		sts[i] = fc_shape_model_sample(m, seed, (uint64_t)i, 4, NULL, &mesh,
		                               &mt[i], &per[i]);
		if (sts[i] == FC_OK) {
			fc_mesh_transform(mesh, 1, fc_quat_identity(),
			                  fc_v3_scale(mt[i].centroid, -1));
			sts[i] = fc_shape_metrics_of_mesh(mesh, m->density, &mt[i]);
		}
		fc_mesh_destroy(&mesh);
	}
	memset(ss, 0, sizeof *ss);
	for (int i = 0; i < n; i++) {
		if (sts[i] != FC_OK && st == FC_OK)
			st = FC_FAIL(sts[i], "sampling shape %d failed", i);
		ss->draws += per[i].draws;
		ss->rejected += per[i].rejected;
	}
	fc_free(per);
	fc_free(sts);
	return st;
}

static fc_status training_metrics(int n, fc_shape_metrics *mt)
{
	/* The built-in model's training population, regenerated. */
	fc_synth_apple p = fc_synth_braeburn();
	fc_status st = FC_OK;
#pragma omp parallel for schedule(dynamic, 4)
	for (int i = 0; i < n; i++) {
		fc_mesh *m = NULL;
		fc_status s = fc_synth_apple_mesh(&p, 2014, (uint64_t)i, 5, &m);
		if (s == FC_OK)
			s = fc_shape_metrics_of_mesh(m, p.density, &mt[i]);
		if (s == FC_OK) {
			fc_mesh_transform(m, 1, fc_quat_identity(),
			                  fc_v3_scale(mt[i].centroid, -1));
			s = fc_shape_metrics_of_mesh(m, p.density, &mt[i]);
		}
		fc_mesh_destroy(&m);
		if (s != FC_OK) {
#pragma omp critical(fc_vv_train)
			st = s;
		}
	}
	return st;
}

static void moments(const fc_shape_metrics *mt, int n, size_t off, double *mean,
                    double *sd, double *x)
{
	for (int i = 0; i < n; i++)
		x[i] = *(const double *)((const char *)&mt[i] + off);
	fc_stat_range r = fc_stat_range_of(x, n);
	*mean = r.mean;
	*sd = r.sd;
}

fc_status fc_vv_shape_population(fc_vv_report *r, const fc_vv_opts *o)
{
	(void)o;
	enum { NT = 200, NG = 500 };
	fc_shape_model *m;
	FC_TRY(fc_shape_model_load("braeburn", &m));
	fc_shape_metrics *tr = fc_malloc(NT, sizeof *tr);
	fc_shape_metrics *ge = fc_malloc(NG, sizeof *ge);
	double *xa = fc_malloc(NG, sizeof *xa), *xb = fc_malloc(NG, sizeof *xb);
	fc_status st = FC_OK;
	FC_CHECK_GOTO(st, tr && ge && xa && xb, FC_ERR_NOMEM, done,
	              "out of memory");
	FC_CHECK_GOTO(st, m->ntrain == NT, FC_ERR_INTERNAL, done,
	              "the built-in model was trained on %d shapes, not %d",
	              m->ntrain, NT);
	FC_TRY_GOTO(st, training_metrics(NT, tr), done);
	fc_sample_stats ss;
	FC_TRY_GOTO(st, sample_many(m, NG, 1, ge, &ss), done);
	double mt_, st_, mg, sg;
	moments(tr, NT, offsetof(fc_shape_metrics, volume), &mt_, &st_, xa);
	moments(ge, NG, offsetof(fc_shape_metrics, volume), &mg, &sg, xb);
	fc_vv_check(r, "volume_mean[cm3]", 1e6 * mg, 1e6 * mt_, 0.03, FC_VV_REL);
	fc_vv_check(r, "volume_sd[cm3]", 1e6 * sg, 1e6 * st_, 0.10, FC_VV_REL);
	double d, p;
	FC_TRY_GOTO(st, fc_ks_2samp(xa, NT, xb, NG, &d, &p), done);
	fc_vv_check(r, "volume_ks_p", p, 0.05, 0, FC_VV_MIN);
	moments(tr, NT, offsetof(fc_shape_metrics, area_per_volume), &mt_, &st_,
	        xa);
	moments(ge, NG, offsetof(fc_shape_metrics, area_per_volume), &mg, &sg,
	        xb);
	fc_vv_check(r, "area_per_volume_mean[1/m]", mg, mt_, 0.03, FC_VV_REL);
	fc_vv_check(r, "area_per_volume_sd[1/m]", sg, st_, 0.10, FC_VV_REL);
	moments(tr, NT, offsetof(fc_shape_metrics, aspect), &mt_, &st_, xa);
	moments(ge, NG, offsetof(fc_shape_metrics, aspect), &mg, &sg, xb);
	fc_vv_check(r, "aspect_mean", mg, mt_, 0.03, FC_VV_REL);
	fc_vv_check(r, "rejection_rate", (double)ss.rejected / ss.draws, 0.5, 0,
	            FC_VV_MAX);
done:
	fc_free(tr);
	fc_free(ge);
	fc_free(xa);
	fc_free(xb);
	fc_shape_model_destroy(&m);
	return st;
}

/* ---------------------------------------------------------------- shape-refit */

fc_status fc_vv_shape_refit(fc_vv_report *r, const fc_vv_opts *o)
{
	(void)o;
	enum { N = 200, NG = 500 };
	fc_shape_model *m = NULL, *refit = NULL;
	FC_TRY(fc_shape_model_load("braeburn", &m));
	const int nc = m->ncoef;
	double *coef = fc_malloc((size_t)N * nc, sizeof *coef);
	fc_shape_metrics *mt = fc_malloc(N, sizeof *mt);
	fc_shape_metrics *ge = fc_malloc(NG, sizeof *ge);
	fc_status *sts = fc_calloc(N, sizeof *sts);
	fc_status st = FC_OK;
	FC_CHECK_GOTO(st, coef && mt && ge && sts, FC_ERR_NOMEM, done,
	              "out of memory");
	fc_shape_fit_opts fo = fc_shape_fit_opts_default();
	fo.degree = m->degree;
	/* As a user's scans: any pose, principal-axis orientation. */
#pragma omp parallel for schedule(dynamic, 4)
	for (int i = 0; i < N; i++) {
		fc_mesh *mesh = NULL;
		fc_shape *s = NULL;
		fc_shape_fit_stats fs;
		sts[i] = fc_shape_model_sample(m, 77, (uint64_t)i, 4, NULL, &mesh,
		                               NULL, NULL);
		if (sts[i] == FC_OK) {
			fc_rng g;
			fc_rng_init(&g, 78, (uint64_t)i);
			fc_quat q = fc_quat_random(fc_rng_uniform(&g),
			                           fc_rng_uniform(&g),
			                           fc_rng_uniform(&g));
			fc_mesh_transform(mesh, 1, q, fc_v3(0.1, -0.2, 0.3));
			sts[i] = fc_shape_fit_mesh(mesh, &fo, "sample", &s, &fs);
		}
		if (sts[i] == FC_OK) {
			memcpy(coef + (size_t)i * nc, s->coef,
			       (size_t)nc * sizeof *coef);
			for (int k = 0; k < mesh->nv; k++)
				mesh->v[k] = fc_m3_tmul_v(
					&fs.frame,
					fc_v3_sub(mesh->v[k], fs.centroid));
			sts[i] = fc_shape_metrics_of_mesh(mesh, m->density, &mt[i]);
		}
		fc_shape_destroy(&s);
		fc_mesh_destroy(&mesh);
	}
	for (int i = 0; i < N; i++)
		FC_CHECK_GOTO(st, sts[i] == FC_OK, sts[i], done,
		              "fitting sample %d failed", i);
	fc_shape_model_opts mo = fc_shape_model_opts_default();
	mo.density = m->density;
	FC_TRY_GOTO(st, fc_shape_model_build(m->degree, coef, N, mt, &mo, &refit),
	            done);
	fc_sample_stats ss;
	FC_TRY_GOTO(st, sample_many(refit, NG, 5, ge, &ss), done);
	double vin = 0, vout = 0;
	for (int i = 0; i < N; i++)
		vin += mt[i].volume / N;
	for (int i = 0; i < NG; i++)
		vout += ge[i].volume / NG;
	fc_vv_check(r, "refit_volume_mean[cm3]", 1e6 * vout, 1e6 * vin, 0.01,
	            FC_VV_REL);
	fc_vv_check(r, "refit_vs_model_volume_mean[cm3]", 1e6 * vout,
	            1e6 * m->volume.mean, 0.01, FC_VV_REL);
done:
	fc_free(coef);
	fc_free(mt);
	fc_free(ge);
	fc_free(sts);
	fc_shape_model_destroy(&m);
	fc_shape_model_destroy(&refit);
	return st;
}

/* ---------------------------------------------------------------- shape-determinism */

static fc_status same_files(const char *a, const char *b, int *same)
{
	char *x = NULL, *y = NULL;
	size_t nx, ny;
	FC_TRY(fc_file_read_all(a, &x, &nx));
	fc_status st = fc_file_read_all(b, &y, &ny);
	if (st == FC_OK)
		*same = nx == ny && !memcmp(x, y, nx);
	fc_free(x);
	fc_free(y);
	return st;
}

fc_status fc_vv_shape_determinism(fc_vv_report *r, const fc_vv_opts *o)
{
	(void)o;
	enum { N = 120 };
	fc_shape_model *m;
	FC_TRY(fc_shape_model_load("braeburn", &m));
	char d1[1200], d2[1200], d3[1200];
	snprintf(d1, sizeof d1, "%s/a", r->workdir);
	snprintf(d2, sizeof d2, "%s/b", r->workdir);
	snprintf(d3, sizeof d3, "%s/c", r->workdir);
	fc_shape_db_opts a = {N, 1, 4, 1}, c = {N, 2, 4, 1};
	fc_status st = FC_OK;
	FC_TRY_GOTO(st, fc_shape_db_generate(m, &a, d1, NULL), done);
	FC_TRY_GOTO(st, fc_shape_db_generate(m, &a, d2, NULL), done);
	FC_TRY_GOTO(st, fc_shape_db_generate(m, &c, d3, NULL), done);
	int identical = 0, differ = 0, good = 0;
	for (int i = 0; i <= N; i++) {
		char name[32], p1[1300], p2[1300], p3[1300];
		if (i == N)
			snprintf(name, sizeof name, "shapes.csv");
		else
			snprintf(name, sizeof name, "%04d.stl", i + 1);
		snprintf(p1, sizeof p1, "%s/%s", d1, name);
		snprintf(p2, sizeof p2, "%s/%s", d2, name);
		snprintf(p3, sizeof p3, "%s/%s", d3, name);
		int s12 = 0, s13 = 0;
		FC_TRY_GOTO(st, same_files(p1, p2, &s12), done);
		FC_TRY_GOTO(st, same_files(p1, p3, &s13), done);
		identical += s12;
		differ += !s13;
		if (i < N) {
			/* read back what the DEM will read */
			fc_mesh *mesh;
			FC_TRY_GOTO(st, fc_stl_read(p1, 0, &mesh), done);
			fc_mesh_topology t;
			fc_status cs = fc_mesh_check(mesh, &t);
			good += cs == FC_OK && t.closed && t.manifold && t.oriented &&
			        t.outward && t.components == 1;
			fc_mesh_destroy(&mesh);
		}
	}
	fc_vv_check(r, "same_seed_identical_files", identical, N + 1, 0,
	            FC_VV_ABS);
	fc_vv_check(r, "other_seed_different_files", differ, N + 1, 0, FC_VV_ABS);
	fc_vv_check(r, "closed_manifold_outward_meshes", good, N, 0, FC_VV_ABS);
done:
	fc_shape_model_destroy(&m);
	return st;
}
