/* fruitcool shape: generate databases, fit models to scans, describe them. */
#include "cli/cli.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* Seed of the built-in synthetic Braeburn training population. */
#define FC_SYNTH_SEED 2014

static void print_range(const char *name, const fc_stat_range *r, double k)
{
	printf("  %-20s %10.4g %10.4g %10.4g %10.4g\n", name, r->mean * k,
	       r->sd * k, r->min * k, r->max * k);
}

static int shape_generate(int argc, char **argv)
{
	fc_params p;
	fc_params_default(&p);
	const char *model = p.shape.model, *out = NULL, *opt;
	long count = p.shape.count, seed = p.shape.seed, level = p.shape.resolution;
	cli_args a;
	cli_args_init(&a, "shape", argc, argv);
	while (cli_next_opt(&a, &opt)) {
		if (!strcmp(opt, "--model")) {
			if (!(model = cli_opt_value(&a, opt)))
				return CLI_USAGE;
		} else if (!strcmp(opt, "--out")) {
			if (!(out = cli_opt_value(&a, opt)))
				return CLI_USAGE;
		} else if (!strcmp(opt, "--count")) {
			if (cli_opt_long(&a, opt, 1, 100000, &count))
				return CLI_USAGE;
		} else if (!strcmp(opt, "--seed")) {
			if (cli_opt_long(&a, opt, 0, 2147483647L, &seed))
				return CLI_USAGE;
		} else if (!strcmp(opt, "--resolution")) {
			if (cli_opt_long(&a, opt, 1, 7, &level))
				return CLI_USAGE;
		} else {
			return cli_usage("shape", "generate: unknown option %s", opt);
		}
	}
	if (a.i < argc)
		return cli_usage("shape", "generate: unexpected argument '%s'",
		                 argv[a.i]);
	if (!out)
		return cli_usage("shape", "generate: --out DIR is required");
	fc_shape_model *m;
	fc_status s = fc_shape_model_load(model, &m);
	if (s != FC_OK)
		return cli_fail(s);
	fc_shape_db_opts o = {(int)count, (uint64_t)seed, (int)level, 1};
	fc_shape_db_stats st;
	s = fc_shape_db_generate(m, &o, out, &st);
	if (s != FC_OK) {
		fc_shape_model_destroy(&m);
		return cli_fail(s);
	}
	printf("shape database: %d %s fruit%s, seed %ld, resolution %ld "
	       "(%d vertices per fruit)\n",
	       st.count, m->cultivar, m->synthetic ? " (synthetic model)" : "",
	       seed, level, 10 * (1 << (2 * level)) + 2);
	printf("  written to %s: 0001.stl .. %04d.stl, shapes.csv, model.shm\n",
	       out, st.count);
	printf("  %-20s %10s %10s %10s %10s\n", "quantity", "mean", "sd", "min",
	       "max");
	print_range("volume [cm3]", &st.volume, 1e6);
	print_range("d_eq [mm]", &st.deq, 1e3);
	print_range("mass [g]", &st.mass, 1e3);
	print_range("height [mm]", &st.height, 1e3);
	print_range("width [mm]", &st.width, 1e3);
	print_range("height/width", &st.aspect, 1);
	print_range("area/volume [1/m]", &st.area_per_volume, 1);
	const fc_sample_stats *ss = &st.sampling;
	printf("  samples drawn %d, rejected %d (%.1f %%): radius %d, volume %d, "
	       "aspect %d, area/volume %d, min radius %d\n",
	       ss->draws, ss->rejected,
	       ss->draws ? 100.0 * ss->rejected / ss->draws : 0.0,
	       ss->rej_radius, ss->rej_volume, ss->rej_aspect, ss->rej_apv,
	       ss->rej_rmin);
	printf("  time %.2f s\n", st.wall_s);
	fc_shape_model_destroy(&m);
	return CLI_OK;
}

static int parse_orient(const char *v, fc_shape_fit_opts *o)
{
	if (!strcmp(v, "principal")) {
		o->orient = FC_ORIENT_PRINCIPAL;
	} else if (!strcmp(v, "none")) {
		o->orient = FC_ORIENT_NONE;
	} else if (!strncmp(v, "axis:", 5)) {
		double x, y, z;
		char extra;
		if (sscanf(v + 5, "%lf,%lf,%lf%c", &x, &y, &z, &extra) != 3)
			return -1;
		o->orient = FC_ORIENT_AXIS;
		o->axis = fc_v3(x, y, z);
	} else {
		return -1;
	}
	return 0;
}

static int shape_fit(int argc, char **argv)
{
	fc_shape_fit_opts fo = fc_shape_fit_opts_default();
	fc_shape_model_opts mo = fc_shape_model_opts_default();
	const char *out = NULL, *opt, *unit = "auto";
	cli_args a;
	cli_args_init(&a, "shape", argc, argv);
	while (cli_next_opt(&a, &opt)) {
		long v;
		const char *s;
		if (!strcmp(opt, "--out")) {
			if (!(out = cli_opt_value(&a, opt)))
				return CLI_USAGE;
		} else if (!strcmp(opt, "--degree")) {
			if (cli_opt_long(&a, opt, 0, 40, &v))
				return CLI_USAGE;
			fo.degree = (int)v;
		} else if (!strcmp(opt, "--directions")) {
			if (cli_opt_long(&a, opt, 16, 1000000, &v))
				return CLI_USAGE;
			fo.directions = (int)v;
		} else if (!strcmp(opt, "--orient")) {
			if (!(s = cli_opt_value(&a, opt)))
				return CLI_USAGE;
			if (parse_orient(s, &fo))
				return cli_usage("shape",
				                 "--orient %s: expected principal, "
				                 "none or axis:X,Y,Z",
				                 s);
		} else if (!strcmp(opt, "--cultivar")) {
			if (!(s = cli_opt_value(&a, opt)))
				return CLI_USAGE;
			snprintf(mo.cultivar, sizeof mo.cultivar, "%s", s);
		} else if (!strcmp(opt, "--density")) {
			if (cli_opt_double(&a, opt, &mo.density))
				return CLI_USAGE;
			if (!(mo.density > 0))
				return cli_usage("shape", "--density must be > 0");
		} else if (!strcmp(opt, "--unit")) {
			if (!(unit = cli_opt_value(&a, opt)))
				return CLI_USAGE;
			if (strcmp(unit, "mm") && strcmp(unit, "m") &&
			    strcmp(unit, "auto"))
				return cli_usage("shape", "--unit: mm, m or auto");
		} else {
			return cli_usage("shape", "fit: unknown option %s", opt);
		}
	}
	if (!out)
		return cli_usage("shape", "fit: --out MODEL.shm is required");
	int n = argc - a.i;
	if (n < 2)
		return cli_usage("shape", "fit: give at least two scans (STL)");
	if (fo.directions < fc_sh_count(fo.degree))
		return cli_usage("shape",
		                 "fit: %d directions cannot fit degree %d "
		                 "(needs >= %d)",
		                 fo.directions, fo.degree, fc_sh_count(fo.degree));
	const int nc = fc_sh_count(fo.degree);
	double *coef = fc_malloc((size_t)n * nc, sizeof *coef);
	fc_shape_metrics *mt = fc_malloc((size_t)n, sizeof *mt);
	if (!coef || !mt) {
		fc_free(coef);
		fc_free(mt);
		return cli_fail(FC_FAIL(FC_ERR_NOMEM, "out of memory"));
	}
	fc_status s = FC_OK;
	double worst = 0;
	fc_progress pr;
	fc_progress_begin(&pr, "fitting", n, "scans");
	for (int k = 0; k < n && s == FC_OK; k++) {
		const char *path = argv[a.i + k];
		fc_mesh *m = NULL;
		fc_shape *sh = NULL;
		fc_shape_fit_stats fs;
		s = fc_stl_read(path, 0, &m);
		if (s == FC_OK) {
			fc_vec3 lo, hi;
			fc_mesh_bounds(m, &lo, &hi);
			double ext = fc_v3_norm(fc_v3_sub(hi, lo));
			int mm = !strcmp(unit, "mm") ||
			         (!strcmp(unit, "auto") && ext > 1.0);
			if (mm)
				fc_mesh_transform(m, 1e-3, fc_quat_identity(),
				                  fc_v3(0, 0, 0));
			s = fc_shape_fit_mesh(m, &fo, path, &sh, &fs);
		}
		if (s == FC_OK) {
			memcpy(coef + (size_t)k * nc, sh->coef,
			       (size_t)nc * sizeof *coef);
			/* metrics in the shape frame */
			for (int i = 0; i < m->nv; i++)
				m->v[i] = fc_m3_tmul_v(&fs.frame,
				                       fc_v3_sub(m->v[i], fs.centroid));
			s = fc_shape_metrics_of_mesh(m, mo.density, &mt[k]);
			worst = fmax(worst, fs.max_error / fs.r_max);
			fc_log(FC_LOG_DEBUG,
			       "%s: rms error %.3g mm, max %.3g mm (%.3f %% of r_max)",
			       path, 1e3 * fs.rms_error, 1e3 * fs.max_error,
			       100 * fs.max_error / fs.r_max);
		}
		fc_shape_destroy(&sh);
		fc_mesh_destroy(&m);
		fc_progress_update(&pr, k + 1, NULL);
	}
	fc_progress_end(&pr, NULL);
	fc_shape_model *model = NULL;
	if (s == FC_OK) {
		char prov[1024];
		snprintf(prov, sizeof prov,
		         "fitted by fruitcool %s to %d scans (%s ... ), degree %d, "
		         "%d directions, orientation %s",
		         fc_version(), n, argv[a.i], fo.degree, fo.directions,
		         fo.orient == FC_ORIENT_PRINCIPAL ? "principal axes" :
		         fo.orient == FC_ORIENT_AXIS ? "given axis" : "as scanned");
		mo.provenance = prov;
		s = fc_shape_model_build(fo.degree, coef, n, mt, &mo, &model);
	}
	if (s == FC_OK)
		s = fc_shape_model_write(model, out);
	if (s == FC_OK)
		printf("model %s: %d scans, degree %d, %s with %d components "
		       "(%.4f of the variance); worst reconstruction error %.3f %% "
		       "of r_max\n",
		       out, n, fo.degree, model->factorisation, model->ncomp,
		       model->variance_kept, 100 * worst);
	fc_shape_model_destroy(&model);
	fc_free(coef);
	fc_free(mt);
	return s == FC_OK ? CLI_OK : cli_fail(s);
}

static int shape_info(int argc, char **argv)
{
	if (argc != 1)
		return cli_usage("shape", "info: give one model name or file");
	fc_shape_model *m;
	fc_status s = fc_shape_model_load(argv[0], &m);
	if (s != FC_OK)
		return cli_fail(s);
	fc_shape *mean = NULL;
	fc_mesh *mesh = NULL;
	fc_shape_metrics mt;
	s = fc_shape_model_mean(m, &mean);
	if (s == FC_OK)
		s = fc_shape_mesh(mean, 5, &mesh);
	if (s == FC_OK)
		s = fc_shape_metrics_of_mesh(mesh, m->density, &mt);
	if (s == FC_OK) {
		printf("cultivar        %s\n", m->cultivar);
		printf("synthetic       %s\n",
		       m->synthetic ? "yes: trained on computer-generated shapes, "
		                      "not scans" : "no");
		printf("provenance      %s\n", m->provenance);
		printf("degree          %d (%d coefficients)\n", m->degree,
		       m->ncoef);
		printf("factor          %s, %d components, %.6f of the variance\n",
		       m->factorisation, m->ncomp, m->variance_kept);
		printf("density         %g kg/m3\n", m->density);
		printf("training        %d shapes\n", m->ntrain);
		printf("  %-20s %10s %10s %10s %10s\n", "quantity", "mean", "sd",
		       "min", "max");
		print_range("volume [cm3]", &m->volume, 1e6);
		print_range("d_eq [mm]", &m->deq, 1e3);
		print_range("height [mm]", &m->height, 1e3);
		print_range("width [mm]", &m->width, 1e3);
		print_range("height/width", &m->aspect, 1);
		print_range("area/volume [1/m]", &m->area_per_volume, 1);
		print_range("min radius [mm]", &m->r_min, 1e3);
		printf("mean shape      volume %.2f cm3, d_eq %.2f mm, height "
		       "%.2f mm, width %.2f mm, mass %.1f g\n",
		       1e6 * mt.volume, 1e3 * mt.deq, 1e3 * mt.height,
		       1e3 * mt.width, 1e3 * mt.mass);
	}
	fc_mesh_destroy(&mesh);
	fc_shape_destroy(&mean);
	fc_shape_model_destroy(&m);
	return s == FC_OK ? CLI_OK : cli_fail(s);
}

static int shape_train(int argc, char **argv)
{
	fc_params p;
	fc_params_default(&p);
	const char *cultivar = "braeburn", *out = NULL, *opt;
	long count = 200, seed = FC_SYNTH_SEED, degree = p.shape.degree;
	cli_args a;
	cli_args_init(&a, "shape", argc, argv);
	while (cli_next_opt(&a, &opt)) {
		if (!strcmp(opt, "--cultivar")) {
			if (!(cultivar = cli_opt_value(&a, opt)))
				return CLI_USAGE;
		} else if (!strcmp(opt, "--out")) {
			if (!(out = cli_opt_value(&a, opt)))
				return CLI_USAGE;
		} else if (!strcmp(opt, "--count")) {
			if (cli_opt_long(&a, opt, 2, 100000, &count))
				return CLI_USAGE;
		} else if (!strcmp(opt, "--seed")) {
			if (cli_opt_long(&a, opt, 0, 2147483647L, &seed))
				return CLI_USAGE;
		} else if (!strcmp(opt, "--degree")) {
			if (cli_opt_long(&a, opt, 1, 40, &degree))
				return CLI_USAGE;
		} else {
			return cli_usage("shape", "train-synthetic: unknown option %s",
			                 opt);
		}
	}
	if (!out)
		return cli_usage("shape", "train-synthetic: --out is required");
	if (strcmp(cultivar, "braeburn"))
		return cli_usage("shape",
		                 "train-synthetic: no synthetic population for "
		                 "'%s' (available: braeburn)",
		                 cultivar);
	fc_blas_serial(); /* the model file must be reproducible bit for bit */
	fc_synth_apple sp = fc_synth_braeburn();
	fc_shape_model *m;
	fc_status s = fc_synth_train(&sp, cultivar, (int)count, (uint64_t)seed,
	                             (int)degree, NULL, &m);
	if (s == FC_OK)
		s = fc_shape_model_write(m, out);
	if (s == FC_OK)
		printf("model %s: %d synthetic %s shapes, degree %ld, %s with %d "
		       "components\n",
		       out, m->ntrain, cultivar, degree, m->factorisation,
		       m->ncomp);
	fc_shape_model_destroy(&m);
	return s == FC_OK ? CLI_OK : cli_fail(s);
}

int cli_cmd_shape(int argc, char **argv)
{
	if (argc < 1)
		return cli_usage("shape", "give a subcommand: generate, fit, info, "
		                          "train-synthetic");
	if (!strcmp(argv[0], "generate"))
		return shape_generate(argc - 1, argv + 1);
	if (!strcmp(argv[0], "fit"))
		return shape_fit(argc - 1, argv + 1);
	if (!strcmp(argv[0], "info"))
		return shape_info(argc - 1, argv + 1);
	if (!strcmp(argv[0], "train-synthetic"))
		return shape_train(argc - 1, argv + 1);
	return cli_usage("shape", "unknown subcommand '%s'", argv[0]);
}
