/* Statistical shape models: build, files, sampling; synthetic apples; radial
 * lookup tables. */
#include "fc_test.h"

#include <string.h>

#include "shape/shape_impl.h"

/* A small population: spheroids with random size and aspect, degree 4. */
static fc_status toy_population(int n, int degree, double *coef,
                                fc_shape_metrics *mt)
{
	const int nc = fc_sh_count(degree);
	fc_rng g;
	fc_rng_init(&g, 11, 0);
	fc_shape_fit_opts o = fc_shape_fit_opts_default();
	o.degree = degree;
	o.directions = 400;
	o.orient = FC_ORIENT_NONE;
	for (int i = 0; i < n; i++) {
		fc_mesh *m;
		FC_TRY(fc_icosphere(4, &m));
		double a = 0.04 * (1 + 0.05 * fc_rng_normal(&g));
		double c = a * (0.8 + 0.03 * fc_rng_normal(&g));
		fc_mesh_transform(m, 1, fc_quat_identity(), fc_v3(0, 0, 0));
		for (int k = 0; k < m->nv; k++)
			m->v[k] = fc_v3(a * m->v[k].x, a * m->v[k].y, c * m->v[k].z);
		fc_shape *s;
		FC_TRY(fc_shape_fit_mesh(m, &o, "toy", &s, NULL));
		memcpy(coef + (size_t)i * nc, s->coef, (size_t)nc * sizeof *coef);
		FC_TRY(fc_shape_metrics_of_mesh(m, 845, &mt[i]));
		fc_shape_destroy(&s);
		fc_mesh_destroy(&m);
	}
	return FC_OK;
}

static void test_model_build_io_sample(void **state)
{
	(void)state;
	const int n = 40, L = 4, nc = fc_sh_count(L);
	double coef[40 * 25];
	fc_shape_metrics mt[40];
	FC_ASSERT_OK(toy_population(n, L, coef, mt));
	fc_shape_model_opts o = fc_shape_model_opts_default();
	snprintf(o.cultivar, sizeof o.cultivar, "toy");
	o.provenance = "unit test";
	fc_shape_model *m;
	FC_ASSERT_OK(fc_shape_model_build(L, coef, n, mt, &o, &m));
	/* two parameters of variation: the covariance is singular */
	assert_string_equal(m->factorisation, "pca");
	assert_true(m->ncomp >= 2 && m->ncomp < nc);
	assert_true(m->variance_kept > 0.999999);
	FC_ASSERT_CLOSE(m->volume.mean, mt[0].volume, 0.2, 0);

	const char *dir = fc_test_dir("model");
	char p1[600], p2[600];
	snprintf(p1, sizeof p1, "%s/toy.shm", dir);
	snprintf(p2, sizeof p2, "%s/toy2.shm", dir);
	FC_ASSERT_OK(fc_shape_model_write(m, p1));
	fc_shape_model *r;
	FC_ASSERT_OK(fc_shape_model_read(p1, &r));
	FC_ASSERT_OK(fc_shape_model_write(r, p2));
	char *a, *b;
	size_t na, nb;
	FC_ASSERT_OK(fc_file_read_all(p1, &a, &na));
	FC_ASSERT_OK(fc_file_read_all(p2, &b, &nb));
	assert_int_equal(na, nb);
	assert_memory_equal(a, b, na);
	fc_free(a);
	fc_free(b);
	assert_string_equal(r->cultivar, "toy");
	assert_int_equal(r->ncomp, m->ncomp);

	/* sampling: reproducible, id-dependent, inside the training range */
	fc_shape *s1, *s2, *s3;
	fc_sample_stats st = {0};
	FC_ASSERT_OK(fc_shape_model_sample(r, 5, 3, 3, &s1, NULL, NULL, &st));
	FC_ASSERT_OK(fc_shape_model_sample(r, 5, 3, 3, &s2, NULL, NULL, NULL));
	FC_ASSERT_OK(fc_shape_model_sample(r, 5, 4, 3, &s3, NULL, NULL, NULL));
	assert_memory_equal(s1->coef, s2->coef, (size_t)nc * sizeof(double));
	assert_memory_not_equal(s1->coef, s3->coef, (size_t)nc * sizeof(double));
	assert_true(st.draws >= 1);
	fc_shape_metrics x;
	fc_mesh *mesh;
	fc_shape_destroy(&s3);
	FC_ASSERT_OK(fc_shape_model_sample(r, 5, 9, 3, &s3, &mesh, &x, NULL));
	assert_true(x.volume >= r->volume.min && x.volume <= r->volume.max);
	fc_mesh_topology t;
	FC_ASSERT_OK(fc_mesh_check(mesh, &t));
	assert_true(t.closed && t.manifold && t.outward);
	fc_mesh_destroy(&mesh);
	fc_shape_destroy(&s1);
	fc_shape_destroy(&s2);
	fc_shape_destroy(&s3);

	/* forcing Cholesky-free PCA on a full-rank model and the mean */
	fc_shape *mean;
	FC_ASSERT_OK(fc_shape_model_mean(r, &mean));
	FC_ASSERT_CLOSE(fc_shape_volume(mean), m->volume.mean, 0.02, 0);
	fc_shape_destroy(&mean);
	fc_shape_model_destroy(&m);
	fc_shape_model_destroy(&r);
	assert_null(r);

	/* too few shapes; identical shapes */
	FC_ASSERT_FAILS(fc_shape_model_build(L, coef, 1, mt, &o, &m), FC_ERR_ARG,
	                "at least 2");
	double same[2 * 25];
	memcpy(same, coef, sizeof(double) * 25);
	memcpy(same + 25, coef, sizeof(double) * 25);
	FC_ASSERT_FAILS(fc_shape_model_build(L, same, 2, mt, &o, &m), FC_ERR_ARG,
	                "identical");
}

static void write_text(const char *path, const char *text)
{
	FILE *f = fopen(path, "w");
	assert_non_null(f);
	fputs(text, f);
	fclose(f);
}

static void test_model_read_errors(void **state)
{
	(void)state;
	const char *dir = fc_test_dir("model");
	char p[600];
	fc_shape_model *m = NULL;
	snprintf(p, sizeof p, "%s/bad1.shm", dir);
	write_text(p, "");
	FC_ASSERT_FAILS(fc_shape_model_read(p, &m), FC_ERR_PARSE, "empty file");
	write_text(p, "solid apple\n");
	FC_ASSERT_FAILS(fc_shape_model_read(p, &m), FC_ERR_PARSE,
	                "bad1.shm:1: not a fruitcool shape model");
	write_text(p, "fruitcool-shape-model 9\n");
	FC_ASSERT_FAILS(fc_shape_model_read(p, &m), FC_ERR_PARSE, "version 9");
	write_text(p, "fruitcool-shape-model 1\ncultivar x\nsynthetic 1\n"
	              "provenance -\ndegree 99\n");
	FC_ASSERT_FAILS(fc_shape_model_read(p, &m), FC_ERR_PARSE,
	                "bad1.shm:5: '99' is not an integer in [0, 40]");
	/* a valid file cut short */
	const int n = 10, L = 2;
	double coef[10 * 9];
	fc_shape_metrics mt[10];
	FC_ASSERT_OK(toy_population(n, L, coef, mt));
	fc_shape_model_opts o = fc_shape_model_opts_default();
	FC_ASSERT_OK(fc_shape_model_build(L, coef, n, mt, &o, &m));
	FC_ASSERT_OK(fc_shape_model_write(m, p));
	fc_shape_model_destroy(&m);
	char *s;
	size_t len;
	FC_ASSERT_OK(fc_file_read_all(p, &s, &len));
	/* a garbled number in the factor */
	char *f = strstr(s, "\nfactor ");
	assert_non_null(f);
	char *num = strchr(f + 1, '\n') + 1;
	char saved = num[0];
	num[0] = 'x';
	write_text(p, s);
	FC_ASSERT_FAILS(fc_shape_model_read(p, &m), FC_ERR_PARSE, "number 1 is bad");
	num[0] = saved;
	/* cut short */
	char *cut = s + len * 3 / 4;
	while (cut > s && cut[-1] != '\n')
		cut--;
	*cut = '\0';
	write_text(p, s);
	FC_ASSERT_FAILS(fc_shape_model_read(p, &m), FC_ERR_PARSE, "end of file");
	assert_null(m);
	fc_free(s);
	FC_ASSERT_FAILS(fc_shape_model_load("no-such-cultivar", &m), FC_ERR_IO,
	                "no built-in shape model 'no-such-cultivar'");
}

static void test_synth_apple(void **state)
{
	(void)state;
	fc_synth_apple p = fc_synth_braeburn();
	fc_mesh *a, *b;
	FC_ASSERT_OK(fc_synth_apple_mesh(&p, 1, 0, 4, &a));
	FC_ASSERT_OK(fc_synth_apple_mesh(&p, 1, 0, 4, &b));
	assert_memory_equal(a->v, b->v, (size_t)a->nv * sizeof(fc_vec3));
	fc_mesh_topology t;
	FC_ASSERT_OK(fc_mesh_check(a, &t));
	assert_true(t.closed && t.manifold && t.outward);
	fc_shape_metrics mt;
	FC_ASSERT_OK(fc_shape_metrics_of_mesh(a, p.density, &mt));
	/* an apple of about the drawn size, flattened, with cavities: the
	 * surface near each pole lies well inside the shoulders */
	assert_true(mt.deq > 0.06 && mt.deq < 0.095);
	assert_true(mt.aspect > 0.7 && mt.aspect < 0.95);
	double ztop = -1, zpole = -1, zbot = 1, zcal = 1;
	for (int i = 0; i < a->nv; i++) {
		fc_vec3 v = a->v[i];
		double c = v.z / fc_v3_norm(v);
		ztop = fmax(ztop, v.z);
		zbot = fmin(zbot, v.z);
		if (c > 0.995)
			zpole = fmax(zpole, v.z);
		if (c < -0.995)
			zcal = fmin(zcal, v.z);
	}
	assert_true(ztop - zpole > 0.003); /* stem cavity deeper than 3 mm */
	fprintf(stderr, "stem %g calyx %g\n", ztop - zpole, zcal - zbot);
	assert_true(zcal - zbot > 0.001);  /* calyx cavity deeper than 1 mm */
	fc_mesh_destroy(&a);
	fc_mesh_destroy(&b);
}

static void test_lut(void **state)
{
	(void)state;
	fc_synth_apple p = fc_synth_braeburn();
	fc_mesh *a;
	FC_ASSERT_OK(fc_synth_apple_mesh(&p, 2, 5, 5, &a));
	fc_shape_fit_opts o = fc_shape_fit_opts_default();
	o.orient = FC_ORIENT_NONE;
	fc_shape *s;
	FC_ASSERT_OK(fc_shape_fit_mesh(a, &o, "apple", &s, NULL));
	fc_radial_lut *l;
	FC_ASSERT_OK(fc_radial_lut_from_shape(s, 48, &l));
	fc_rng g;
	fc_rng_init(&g, 8, 0);
	double emax = 0, gmax = 0;
	for (int i = 0; i < 2000; i++) {
		fc_quat q = fc_quat_random(fc_rng_uniform(&g), fc_rng_uniform(&g),
		                           fc_rng_uniform(&g));
		fc_vec3 u = fc_quat_rotate(q, fc_v3(0, 0, 1));
		fc_vec3 x = fc_v3_scale(u, 0.03 + 0.02 * fc_rng_uniform(&g));
		fc_vec3 grad;
		double r = fc_radial_lut_eval(l, x, &grad);
		emax = fmax(emax, fabs(r - fc_shape_radius(s, u)));
		/* the gradient against a central difference of the SH function */
		const double h = 1e-6;
		for (int k = 0; k < 3; k++) {
			fc_vec3 xp = x, xm = x;
			fc_v3_set(&xp, k, fc_v3_get(x, k) + h);
			fc_v3_set(&xm, k, fc_v3_get(x, k) - h);
			double d = (fc_shape_radius(s, fc_v3_normalize(xp)) -
			            fc_shape_radius(s, fc_v3_normalize(xm))) /
			           (2 * h);
			gmax = fmax(gmax, fabs(d - fc_v3_get(grad, k)));
		}
	}
	/* r to a micrometre, slopes to 1 % of a radian per radian */
	assert_true(emax < 1e-6);
	assert_true(gmax < 0.01);
	/* the same from the mesh by ray casting */
	fc_radial_lut *lm;
	FC_ASSERT_OK(fc_radial_lut_from_mesh(a, fc_v3(0, 0, 0), 32, "apple", &lm));
	assert_true(lm->r_min > 0.01 && lm->r_max < 0.06);
	FC_ASSERT_CLOSE(fc_radial_lut_eval(lm, fc_v3(1, 0, 0), NULL),
	                fc_radial_lut_eval(l, fc_v3(1, 0, 0), NULL), 0.01, 0);
	fc_radial_lut_destroy(&lm);
	fc_radial_lut_destroy(&l);
	assert_null(l);
	fc_shape_destroy(&s);
	fc_mesh_destroy(&a);
}

static void test_equiv(void **state)
{
	(void)state;
	fc_shape_metrics m = {0};
	m.deq = 0.08;
	m.dsauter = 0.075;
	fc_equiv e;
	FC_ASSERT_OK(fc_equiv_parse("volume", &e));
	FC_ASSERT_CLOSE(fc_shape_equiv_radius(&m, e), 0.04, 1e-15, 0);
	FC_ASSERT_OK(fc_equiv_parse("Sauter", &e));
	FC_ASSERT_CLOSE(fc_shape_equiv_radius(&m, e), 0.0375, 1e-15, 0);
	FC_ASSERT_FAILS(fc_equiv_parse("hydraulic", &e), FC_ERR_ARG,
	                "hydraulic");
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_model_build_io_sample),
		cmocka_unit_test(test_model_read_errors),
		cmocka_unit_test(test_synth_apple),
		cmocka_unit_test(test_lut),
		cmocka_unit_test(test_equiv),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
