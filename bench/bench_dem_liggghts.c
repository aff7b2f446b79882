/* The sphere-packing job shared with LIGGGHTS (bench/dem_liggghts.sh).
 *
 *   bench_dem_liggghts gen SEED DIR     write DIR/spheres.txt (id d x y z),
 *                                       DIR/data.liggghts, DIR/in.liggghts
 *   bench_dem_liggghts run DIR SEED     settle DIR/spheres.txt with fruitcool
 *   bench_dem_liggghts analyse FILE     the packing statistics of a final
 *                                       sphere list (from LIGGGHTS)
 *
 * The job: 55 spheres with the volume-equivalent diameters of Braeburn
 * apples drawn from the built-in model, on fruitcool's insertion lattice
 * above the inner box of the open 400 x 300 x 270 mm carton (5 mm board),
 * Hertz-Mindlin with history and EPSD rolling resistance, the default
 * [packing] material, dropped by gravity until settled (kinetic energy per
 * sphere below 1e-7 J and fastest surface point below 5 mm/s on 3
 * consecutive checks 0.1 s apart, after the fall time).
 * Prints TSV lines: code seed n wall_s steps sim_s fill_mean_m solid_fill
 * us_per_particle_step. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fruitcool/fruitcool.h"
#include "fruitcool/dem.h"
#include "fruitcool/study.h"

#define NSPH 55

static fc_status open_box(fc_package **p)
{
	return fc_package_create_preset("open-box", p);
}

static int die(void)
{
	fprintf(stderr, "%s\n", fc_error_message());
	return 1;
}

static int gen(long seed, const char *dir)
{
	fc_shape_model *m;
	if (fc_shape_model_load("braeburn", &m) != FC_OK)
		return die();
	fc_package *pkg;
	if (open_box(&pkg) != FC_OK)
		return die();
	fc_dem_opts o = fc_dem_opts_default();
	fc_dem *d;
	if (fc_dem_create(&o, pkg, &d) != FC_OK)
		return die();
	/* 120 candidate diameters, as a database would give */
	for (int i = 0; i < 120; i++) {
		fc_shape_metrics mt;
		int k;
		if (fc_shape_model_sample(m, 1, (uint64_t)i, 3, NULL, NULL, &mt, NULL) ||
		    fc_dem_add_sphere_shape(d, 0.5 * mt.deq, &k))
			return die();
	}
	fc_fill_opts fo = {NSPH, (uint64_t)seed, 0};
	if (fc_dem_place(d, &fo) != FC_OK || fc_mkdir_p(dir) != FC_OK)
		return die();
	double zmax = 0;
	for (int i = 0; i < fc_dem_count(d); i++) {
		fc_dem_body b;
		fc_dem_get_body(d, i, &b);
		zmax = fmax(zmax, b.c.z);
	}
	fc_dem_choose_dt(d, sqrt(2 * o.gravity * zmax));
	char path[4096];
	snprintf(path, sizeof path, "%s/spheres.txt", dir);
	FILE *f = fopen(path, "w"), *g;
	if (!f)
		return 1;
	fprintf(f, "# id d x y z (m)\n");
	snprintf(path, sizeof path, "%s/data.liggghts", dir);
	g = fopen(path, "w");
	if (!g)
		return 1;
	fc_vec3 lo, hi;
	fc_package_inner(pkg, &lo, &hi);
	fprintf(g, "LIGGGHTS data file: fruitcool sphere job, seed %ld\n\n%d atoms\n"
	           "2 atom types\n\n%.6f %.6f xlo xhi\n%.6f %.6f ylo yhi\n"
	           "%.6f %.6f zlo zhi\n\nAtoms\n\n",
	        seed, NSPH, pkg->lo.x - 0.01, pkg->hi.x + 0.01, pkg->lo.y - 0.01,
	        pkg->hi.y + 0.01, pkg->lo.z - 0.01, zmax + 0.2);
	for (int i = 0; i < fc_dem_count(d); i++) {
		fc_dem_body b;
		fc_dem_get_body(d, i, &b);
		fprintf(f, "%d %.9f %.9f %.9f %.9f\n", i + 1, 2 * b.radius_eq, b.c.x,
		        b.c.y, b.c.z);
		/* atom_style sphere: id type diameter density x y z */
		fprintf(g, "%d 1 %.9f %.6f %.9f %.9f %.9f\n", i + 1, 2 * b.radius_eq,
		        o.mat.density, b.c.x, b.c.y, b.c.z);
	}
	fclose(f);
	fclose(g);
	double t_fall = sqrt(2 * (zmax - lo.z) / o.gravity);
	double t_min = fmax(o.t_min, t_fall);
	const fc_dem_material *mt = &o.mat;
	snprintf(path, sizeof path, "%s/in.liggghts", dir);
	g = fopen(path, "w");
	if (!g)
		return 1;
	fprintf(g,
	        "# the fruitcool sphere job (bench/bench_dem_liggghts.c), seed %ld\n"
	        "atom_style granular\natom_modify map array\nboundary f f f\n"
	        "newton off\ncommunicate single vel yes\nunits si\n"
	        "soft_particles yes\n"
	        "read_data data.liggghts\n"
	        "neighbor %.4f bin\nneigh_modify delay 0\n"
	        "fix m1 all property/global youngsModulus peratomtype %g %g\n"
	        "fix m2 all property/global poissonsRatio peratomtype %g %g\n"
	        "fix m3 all property/global coefficientRestitution peratomtypepair 2 "
	        "%g %g %g %g\n"
	        "fix m4 all property/global coefficientFriction peratomtypepair 2 "
	        "%g %g %g %g\n"
	        "fix m5 all property/global coefficientRollingFriction peratomtypepair 2 "
	        "%g %g %g %g\n"
	        "fix m6 all property/global coefficientRollingViscousDamping "
	        "peratomtypepair 2 %g %g %g %g\n"
	        "pair_style gran model hertz tangential history rolling_friction epsd "
	        "limitForce on\npair_coeff * *\n"
	        "timestep %.9g\n"
	        "fix gravi all gravity %g vector 0.0 0.0 -1.0\n",
	        seed, 0.01, mt->E, mt->E_wall, mt->nu, mt->nu_wall, mt->restitution,
	        mt->restitution, mt->restitution, mt->restitution, mt->mu_ff, mt->mu_fw,
	        mt->mu_fw, mt->mu_fw, mt->mu_roll, mt->mu_roll, mt->mu_roll,
	        mt->mu_roll, mt->eta_roll, mt->eta_roll, mt->eta_roll, mt->eta_roll,
	        fc_dem_dt(d, NULL, NULL), o.gravity);
	const char *names[5] = {"xplane", "xplane", "yplane", "yplane", "zplane"};
	const double pos[5] = {lo.x, hi.x, lo.y, hi.y, lo.z};
	for (int w = 0; w < 5; w++)
		fprintf(g, "fix w%d all wall/gran model hertz tangential history "
		           "rolling_friction epsd primitive type 2 %s %.9f limitForce on\n",
		        w, names[w], pos[w]);
	int chunk = (int)ceil(o.check_interval / fc_dem_dt(d, NULL, NULL));
	fprintf(g,
	        "fix integr all nve/sphere\n"
	        "compute rke all erotate/sphere\n"
	        "compute pa all property/atom omegax omegay omegaz radius\n"
	        "variable sp atom sqrt(vx*vx+vy*vy+vz*vz)+"
	        "sqrt(c_pa[1]*c_pa[1]+c_pa[2]*c_pa[2]+c_pa[3]*c_pa[3])*c_pa[4]\n"
	        "compute vmax all reduce max v_sp\n"
	        "variable kea equal (ke+c_rke)/count(all)\n"
	        "variable vm equal c_vmax\n"
	        "thermo_style custom step time ke v_kea v_vm\nthermo %d\n"
	        "thermo_modify lost error norm no\n"
	        "run %d\n"
	        "variable ok equal 0\nvariable k loop %d\nlabel loop\n"
	        "run %d\n"
	        "if \"(${kea} < %g) && (${vm} < %g)\" then \"variable ok equal "
	        "${ok}+1\" else \"variable ok equal 0\"\n"
	        "if \"${ok} >= %d\" then \"jump SELF done\"\n"
	        "next k\njump SELF loop\nlabel done\n"
	        "write_dump all custom final.txt id diameter x y z modify sort id\n",
	        chunk, (int)ceil(t_min / fc_dem_dt(d, NULL, NULL)),
	        (int)ceil(o.t_max / o.check_interval), chunk, o.settle_ke,
	        o.settle_speed, o.settle_checks);
	fclose(g);
	fc_dem_destroy(&d);
	fc_package_destroy(&pkg);
	fc_shape_model_destroy(&m);
	return 0;
}

/* A DEM holding spheres at given positions (to run or to analyse). */
static int spheres_dem(const char *list, fc_dem **out, double *zmax)
{
	int n;
	double *dd;
	fc_vec3 *c;
	if (fc_study_read_spheres(list, &n, &dd, &c) != FC_OK)
		return die();
	fc_package *pkg;
	if (open_box(&pkg) != FC_OK)
		return die();
	fc_dem_opts o = fc_dem_opts_default();
	*zmax = 0;
	for (int i = 0; i < n; i++)
		*zmax = fmax(*zmax, c[i].z);
	fc_vec3 lo, hi;
	fc_package_inner(pkg, &lo, &hi);
	o.t_min = fmax(o.t_min, sqrt(2 * (*zmax - lo.z) / o.gravity));
	if (fc_dem_create(&o, pkg, out) != FC_OK)
		return die();
	for (int i = 0; i < n; i++) {
		int k;
		if (fc_dem_add_sphere_shape(*out, 0.5 * dd[i], &k) ||
		    fc_dem_add_body(*out, k, c[i], fc_quat_identity(), fc_v3(0, 0, 0),
		                    NULL))
			return die();
	}
	fc_free(dd);
	fc_free(c);
	fc_package_destroy(&pkg);
	return 0;
}

static void report(const char *code, const char *tag, fc_dem *d, double wall,
                   long steps, double sim)
{
	fc_packing_stats ps;
	fc_dem_analyse(d, 200000, 1, &ps);
	printf("%s\t%s\t%d\t%.3f\t%ld\t%.3f\t%.5f\t%.4f\t%.3f\n", code, tag,
	       fc_dem_count(d), wall, steps, sim, ps.fill_mean, ps.solid_fill,
	       steps ? 1e6 * wall / ((double)steps * fc_dem_count(d)) : 0.0);
}

int main(int argc, char **argv)
{
	fc_log_set_level(FC_LOG_WARN);
	if (argc == 4 && !strcmp(argv[1], "gen"))
		return gen(atol(argv[2]), argv[3]);
	if (argc == 4 && !strcmp(argv[1], "run")) {
		char path[4096];
		snprintf(path, sizeof path, "%s/spheres.txt", argv[2]);
		fc_dem *d;
		double zmax;
		if (spheres_dem(path, &d, &zmax))
			return 1;
		fc_dem_choose_dt(d, sqrt(2 * 9.81 * zmax));
		double t0 = fc_time_now();
		int settled;
		if (fc_dem_settle(d, &settled) != FC_OK)
			return die();
		long steps;
		double sim = fc_dem_time(d, &steps);
		report("fruitcool", argv[3], d, fc_time_now() - t0, steps, sim);
		fc_dem_destroy(&d);
		return settled ? 0 : 2;
	}
	if (argc == 7 && !strcmp(argv[1], "analyse")) {
		/* FILE TAG wall_s steps sim_s (the run's own figures) */
		fc_dem *d;
		double zmax;
		if (spheres_dem(argv[2], &d, &zmax))
			return 1;
		report("liggghts", argv[3], d, atof(argv[4]), atol(argv[5]),
		       atof(argv[6]));
		fc_dem_destroy(&d);
		return 0;
	}
	fprintf(stderr, "usage: bench_dem_liggghts gen SEED DIR | run DIR SEED | "
	                "analyse FILE TAG WALL_S STEPS SIM_S\n");
	return 2;
}
