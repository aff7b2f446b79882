/* The synthetic apple population that stands in for CT scans.
 *
 * Each apple is a radial function about its origin, z up the stem-calyx
 * axis (theta from the stem end):
 *
 *   r(u) = s * r_e(theta) (1 + tau cos theta)
 *            (1 - d_s exp(-(theta / w_s)^2)) (1 - d_c exp(-((pi - theta) / w_c)^2))
 *            (1 + A Re[((x + i y) e^{-i phi0})^5] (1 - z / 2) / 1.5)
 *            (1 + sum_{l=2..4} a_lm sqrt(4 pi / (2l + 1)) Y_lm(u))
 *
 * with r_e the radius of an oblate spheroid of axis ratio q, a stem and a
 * calyx cavity, a conical taper, five-fold lobing stronger towards the
 * calyx, and a random low-order asymmetry. The scale s gives the drawn
 * volume-equivalent diameter exactly. Every factor is smooth on the sphere
 * (the cavity exponents are analytic in z near their poles and negligible
 * at the opposite one). The parameters and where their values come from are
 * in docs/shape.md.
 */
#include "shape/shape_impl.h"

#include <math.h>
#include <string.h>

fc_synth_apple fc_synth_braeburn(void)
{
	fc_synth_apple p;
	/* Size: 55 fruit at 58.4 % porosity in the 32.4 L Supervent of the
	 * seed study give ~245 cm^3 per fruit, d_eq ~ 77.6 mm; spread 6 % (the
	 * 5-8 % coefficient of variation of graded apples). */
	p.deq_mean = 0.0776;
	p.deq_sd = 0.06 * 0.0776;
	/* Axis ratio chosen so that height / width (calipers, shoulders
	 * included) averages ~0.82, the Braeburn value of the UK National
	 * Fruit Collection (55.4 / 67.6 mm). */
	p.flat_mean = 0.965;
	p.flat_sd = 0.03;
	p.taper_mean = 0.06;
	p.taper_sd = 0.02;
	p.stem_depth_mean = 0.32;
	p.stem_depth_sd = 0.04;
	p.stem_width_mean = 0.40;
	p.stem_width_sd = 0.05;
	p.calyx_depth_mean = 0.24;
	p.calyx_depth_sd = 0.03;
	p.calyx_width_mean = 0.34;
	p.calyx_width_sd = 0.04;
	p.lobe_mean = 0.015;
	p.lobe_sd = 0.006;
	p.asym_sd = 0.010;
	/* Flesh density of apple (Ramaswamy & Tung 1981, Golden Delicious). */
	p.density = 845.0;
	return p;
}

#define NASYM 21 /* SH of degree 2..4: 5 + 7 + 9 */

typedef struct apple {
	double q, tau, ds, ws, dc, wc, lobe, phi0;
	double asym[NASYM];
	double scale;
} apple;

static double clampd(double x, double lo, double hi)
{
	return x < lo ? lo : (x > hi ? hi : x);
}

static double apple_r(void *user, fc_vec3 u)
{
	const apple *a = user;
	double z = clampd(u.z, -1.0, 1.0);
	double th = acos(z), st2 = 1.0 - z * z;
	double re = 1.0 / sqrt(st2 + z * z / (a->q * a->q));
	double r = re * (1.0 + a->tau * z);
	double xs = th / a->ws, xc = (FC_PI - th) / a->wc;
	r *= 1.0 - a->ds * exp(-xs * xs);
	r *= 1.0 - a->dc * exp(-xc * xc);
	/* Re[((x + iy) e^{-i phi0})^5]: smooth five-fold lobes. */
	double c0 = cos(a->phi0), s0 = sin(a->phi0);
	double xr = u.x * c0 + u.y * s0, xi = u.y * c0 - u.x * s0;
	double pr = 1, pi = 0;
	for (int k = 0; k < 5; k++) {
		double t = pr * xr - pi * xi;
		pi = pr * xi + pi * xr;
		pr = t;
	}
	r *= 1.0 + a->lobe * pr * (1.0 - 0.5 * z) / 1.5;
	double y[25];
	fc_sh_basis(4, u, y);
	double pert = 0;
	for (int l = 2, k = 0; l <= 4; l++)
		for (int m = -l; m <= l; m++, k++)
			pert += a->asym[k] * sqrt(4.0 * FC_PI / (2 * l + 1)) *
			        y[fc_sh_index(l, m)];
	r *= 1.0 + pert;
	return a->scale * r;
}

static double apple_r3(void *user, fc_vec3 u)
{
	double r = apple_r(user, u);
	return r * r * r / 3.0;
}

/* Draw apple `id`; the order of the draws is part of the population's
 * definition (changing it changes data/models/braeburn.shm). */
static void draw_apple(const fc_synth_apple *p, uint64_t seed, uint64_t id,
                       apple *a)
{
	fc_rng g;
	fc_rng_init(&g, seed, id);
	double deq = p->deq_mean + p->deq_sd * fc_rng_normal(&g);
	deq = clampd(deq, p->deq_mean - 4 * p->deq_sd,
	             p->deq_mean + 4 * p->deq_sd);
	a->q = clampd(p->flat_mean + p->flat_sd * fc_rng_normal(&g), 0.5, 1.5);
	a->tau = clampd(p->taper_mean + p->taper_sd * fc_rng_normal(&g), -0.3,
	                0.3);
	a->ds = clampd(p->stem_depth_mean + p->stem_depth_sd * fc_rng_normal(&g),
	               0.0, 0.4);
	a->ws = clampd(p->stem_width_mean + p->stem_width_sd * fc_rng_normal(&g),
	               0.2, 0.8);
	a->dc = clampd(p->calyx_depth_mean +
	                       p->calyx_depth_sd * fc_rng_normal(&g),
	               0.0, 0.4);
	a->wc = clampd(p->calyx_width_mean +
	                       p->calyx_width_sd * fc_rng_normal(&g),
	               0.2, 0.8);
	a->lobe = clampd(p->lobe_mean + p->lobe_sd * fc_rng_normal(&g), 0.0,
	                 0.1);
	a->phi0 = 2.0 * FC_PI * fc_rng_uniform(&g);
	for (int k = 0; k < NASYM; k++)
		a->asym[k] = p->asym_sd * fc_rng_normal(&g);
	/* Scale to the drawn volume. The quadrature is converged to ~1e-10 for
	 * these smooth shapes. */
	a->scale = 1.0;
	double v0 = fc_sphere_quadrature(96, 192, apple_r3, a);
	double v = FC_PI * deq * deq * deq / 6.0;
	a->scale = cbrt(v / v0);
}

fc_status fc_synth_apple_mesh(const fc_synth_apple *p, uint64_t seed,
                              uint64_t id, int level, fc_mesh **out)
{
	apple a;
	draw_apple(p, seed, id, &a);
	fc_mesh *sphere;
	FC_TRY(fc_icosphere(level, &sphere));
	fc_status st = fc_mesh_radial(sphere, apple_r, &a, out);
	fc_mesh_destroy(&sphere);
	FC_TRY(st);
	return FC_OK;
}

fc_status fc_synth_train(const fc_synth_apple *p, const char *cultivar,
                         int count, uint64_t seed, int degree,
                         fc_shape_metrics *metrics, fc_shape_model **out)
{
	*out = NULL;
	FC_CHECK(count >= 2, FC_ERR_ARG, "a training population needs >= 2 "
	                                 "shapes");
	const int nc = fc_sh_count(degree), level = 5;
	fc_shape_fit_opts fo = fc_shape_fit_opts_default();
	fo.degree = degree;
	fo.orient = FC_ORIENT_NONE; /* the stem-calyx axis is known: z */
	if (fo.directions < 2 * nc)
		fo.directions = 2 * nc;
	double *coef = fc_malloc((size_t)count * nc, sizeof *coef);
	fc_shape_metrics *mt = metrics ? metrics :
	                                 fc_malloc((size_t)count, sizeof *mt);
	if (!coef || !mt) {
		fc_free(coef);
		if (!metrics)
			fc_free(mt);
		return FC_FAIL(FC_ERR_NOMEM, "out of memory");
	}
	fc_status st = FC_OK;
	fc_progress pr;
	fc_progress_begin(&pr, "training", count, "shapes");
	for (int i = 0; i < count && st == FC_OK; i++) {
		fc_mesh *m = NULL;
		fc_shape *s = NULL;
		char name[64];
		snprintf(name, sizeof name, "synthetic apple %d", i);
		st = fc_synth_apple_mesh(p, seed, (uint64_t)i, level, &m);
		if (st == FC_OK)
			st = fc_shape_fit_mesh(m, &fo, name, &s, NULL);
		if (st == FC_OK) {
			memcpy(coef + (size_t)i * nc, s->coef,
			       (size_t)nc * sizeof *coef);
			fc_mass_props mp;
			st = fc_mesh_mass_props(m, &mp);
			if (st == FC_OK) {
				fc_mesh_transform(m, 1.0, fc_quat_identity(),
				                  fc_v3_scale(mp.centroid, -1));
				st = fc_shape_metrics_of_mesh(m, p->density, &mt[i]);
			}
		}
		fc_shape_destroy(&s);
		fc_mesh_destroy(&m);
		fc_progress_update(&pr, i + 1, NULL);
		if (fc_interrupt_requested() && st == FC_OK)
			st = FC_FAIL(FC_ERR_INTERRUPTED, "training interrupted");
	}
	fc_progress_end(&pr, NULL);
	if (st == FC_OK) {
		char prov[1024];
		snprintf(prov, sizeof prov,
		         "synthetic training population of %d apple-like shapes "
		         "(fc_synth_%s, seed %llu; stem and calyx cavities, "
		         "five-fold lobing, taper, random asymmetry; d_eq %.1f +- "
		         "%.1f mm), meshed at icosphere level %d, fitted along "
		         "their known stem-calyx axis over %d directions; "
		         "regenerate with `fruitcool shape train-synthetic`",
		         count, cultivar, (unsigned long long)seed,
		         1e3 * p->deq_mean, 1e3 * p->deq_sd, level, fo.directions);
		fc_shape_model_opts mo = fc_shape_model_opts_default();
		snprintf(mo.cultivar, sizeof mo.cultivar, "%s", cultivar);
		mo.density = p->density;
		mo.synthetic = 1;
		mo.provenance = prov;
		st = fc_shape_model_build(degree, coef, count, mt, &mo, out);
	}
	fc_free(coef);
	if (!metrics)
		fc_free(mt);
	return st;
}
