/**
# study — the stages of `fruitcool run` and their files

A study runs, in a run folder: the shape database, the packing (fruit and
their equivalent spheres), and then, for each scene and airflow rate, the
flow and heat transfer, and finally the report. Each stage writes its
outputs atomically and records the hash of what made them, so that a rerun
skips a stage whose outputs are current.

`fc_study_run()` is the whole pipeline; the stage functions and the
measurements it uses are public so that tests and other front ends can
call them one by one. Definitions of every metric: `docs/study.md`.
*/
#ifndef FRUITCOOL_STUDY_H
#define FRUITCOOL_STUDY_H

#include "fruitcool/core.h"
#include "fruitcool/dem.h"
#include "fruitcool/flow.h"
#include "fruitcool/grid.h"
#include "fruitcool/params.h"
#include "fruitcool/scene.h"

#ifdef __cplusplus
extern "C" {
#endif

/**
 * The shape database of a case: `packing.database` when set, else one
 * generated from [shape] into OUT/shapes (skipped when current). The folder
 * is returned in `dir`.
 */
FC_API fc_status fc_study_shapes(const fc_params *p, const char *out,
                                 char *dir, size_t n);

/** What the packing stage measured. */
typedef struct fc_pack_result {
	fc_fill_stats fill;
	fc_packing_stats fruit;
	fc_scene_overlaps spheres;
	double sphere_solid_box;   /* solid fraction of the sphere scene */
	double area_ratio;         /* sphere area / fruit area - 1 */
	int count;
} fc_pack_result;

/**
 * The packing stage: DEM packing of the case's fruit (or of its sphere list)
 * into its package. Writes OUT/packing.csv, scene.fcs, scene-spheres.fcs,
 * packed.stl, packing.vtp and packing-summary.tsv. `r` may be NULL.
 */
FC_API fc_status fc_study_pack(const fc_params *p, const char *out,
                               fc_pack_result *r);

/**
 * Read a sphere list: lines "id d x y z" (SI: diameter and centre in metres;
 * '#' comments). Errors name the file and line. *n spheres; the caller
 * frees *d and *c with fc_free.
 */
FC_API fc_status fc_study_read_spheres(const char *path, int *n, double **d,
                                       fc_vec3 **c);

/**
 * The CFD grid of a study around package `pkg`: along x the air upstream
 * and downstream ([study] upstream, downstream), cells of at most
 * `study.cell` over the package and two cells around it, growing by
 * `study.growth` up to `study.cell_far` outside; along y and z the
 * package's outer cross-section. Inside, nodes lie on the faces of the
 * boards and on the edges of the vent holes, equal cells between them
 * (docs/study.md, "Grid"). `nodes` receives the allocated
 * node arrays referenced by `go` (caller frees nodes[0..2] with fc_free).
 */
FC_API fc_status fc_study_grid(const fc_params *p, const fc_package *pkg,
                               fc_grid_opts *go, double *nodes[3]);

/** Inlet velocity [m/s] of an airflow rate [l/(kg s)] for `mass` [kg] of
 * fruit behind a frontal `area` [m^2]. */
FC_API double fc_study_inlet_velocity(double rate, double mass, double area);

/** Parse "1 2 3" into v (at most max); the count, or -1 on bad text. */
FC_API int fc_study_parse_list(const char *s, double *v, int max);

/* ------------------------------------------------------------------ metrics */

/**
 * Area-averaged static pressure [Pa] over the fluid part of the plane
 * x = const (linear between the cell centres that bracket it; a solid
 * cell's neighbour stands in for it). NaN when the plane is outside the
 * grid or wholly solid. Collective.
 */
FC_API double fc_study_plane_pressure(fc_flow *f, double x);

/**
 * Share of the volume flow through the x-face plane nearest to `x` that
 * passes farther than `dist` from every body of `sc` (bodies taken as their
 * volume-equivalent spheres): the air that bypasses the fruit. Collective.
 */
FC_API fc_status fc_study_bypass(fc_flow *f, const fc_scene *sc, double x,
                                 double dist, double *share);

/** A y-z section of the velocity magnitude (NaN in solid cells). */
typedef struct fc_study_map {
	int nx, ny;        /* cells across (y) and up (z) */
	double x;          /* position of the section [m] */
	double *xc, *yc;   /* cell centres [m] */
	double *val;       /* nx * ny, y fastest [m/s] */
} fc_study_map;

/** The velocity magnitude on the cells of the plane x (every rank gets
 * the whole section). Collective. Free with fc_study_map_free(). */
FC_API fc_status fc_study_section(fc_flow *f, double x, fc_study_map *m);
FC_API void fc_study_map_free(fc_study_map *m);

/** Richardson extrapolation of a three-grid sequence. */
typedef struct fc_richardson {
	double order;        /* observed order p (NaN if not monotone) */
	double extrapolated; /* f_0 + (f_0 - f_1) / (r^p - 1) */
	double error;        /* |f_ext - f_0| / |f_ext| (spread if not monotone) */
	double gci;          /* grid convergence index of the fine grid, Fs 1.25 */
	int monotone;        /* 1 when the three values converge monotonically */
} fc_richardson;

/**
 * Extrapolate f[0] (finest), f[1], f[2] (coarsest) on grids refined by the
 * constant ratio r > 1 (Roache 1994; Celik et al. 2008). Returns 1 when the
 * sequence converges monotonically, 0 otherwise (then `error` is the
 * relative spread of the three values).
 */
FC_API int fc_study_richardson(const double f[3], double r, fc_richardson *out);

/* ------------------------------------------------------------------ the study */

/** One CFD run of a study: a scene at an airflow rate on a grid. */
typedef struct fc_study_cfd {
	char geometry[16];   /* "fruit" or "spheres" */
	double rate;         /* airflow rate [l/(kg s)] */
	int level;           /* 0: the study's grid; 1, 2: coarser by grid_ratio */
	double cell;         /* cell size in the package [m] */
	char dir[4096];      /* its folder */
	int done;            /* 1 when its metrics are current */
	int skipped;         /* 1 when this call found them current */
	/* what it measured (docs/study.md) */
	double cells, iterations, converged, res_max, mon_change;
	double u_in, mass, frontal_area, nfruit;
	double dp_box, dp_fruit, h_avg, h_cv, h_min, h_max, bypass;
	double q_fruit, vapour, balance_heat, balance_vapour, hm_avg;
	/* the first law's bound on h_avg with T_ref the inlet temperature,
	 * rho c_p Q_air / A_fruit (all air leaving at the fruit temperature)
	 * [W m^-2 K^-1], and how far the air is heated towards it,
	 * q_fruit / (rho c_p Q_air (T_fruit - T_in)) = h_avg / h_limit [-] */
	double h_limit, air_effectiveness;
	/* the mean h on the log-mean temperature difference between the air
	 * and the fruit, h_limit ln(1 / (1 - air_effectiveness)): the box as a
	 * heat exchanger with the fruit at one temperature (0 where the
	 * effectiveness is not in (0, 1)) [W m^-2 K^-1] */
	double h_lm;
	double wall_s, us_per_cell_iter;
	/* the cooling of the fruit ([cooling] enabled; else 0) [s], [kg] */
	double cool_t78_max, cool_t78_mean, cool_t78_cv, cool_t78_spread;
	double cool_thalf_mean, cool_moisture, cool_balance;
	/* the h monitor (study.h_monitor): checks made, and the relative
	 * change of the mean h and the largest of a fruit's h between the
	 * last two (NAN: fewer than two) */
	double h_checks, h_change, h_fruit_change;
	/* cooling.air = conjugate: (heat carried off by the air - heat lost
	 * by the fruit) / heat lost, over the cooling */
	double cool_air_balance;
	/* air entering through the outlet over the net flow through it, the
	 * backflow of jets or a wake that reaches the outlet (NAN: not
	 * measured, a run stored before the figure) [-] */
	double outlet_backflow;
} fc_study_cfd;

/** A study: its runs and where they are. */
typedef struct fc_study {
	char out[4096];
	int nrun;
	fc_study_cfd *run;
	double wall_shapes, wall_pack, wall_report;
	fc_pack_result pack;
} fc_study;

/**
 * The whole study of a case: shapes, packing, every CFD run (each scene of
 * `study.geometries` at each of `study.rates`, plus the coarser grids of a
 * grid study), and the report, in folder `out`. Each stage is skipped when
 * its outputs are current and resumed from its last state when it was
 * interrupted. `*st` (may be NULL) receives the runs; free with
 * fc_study_free(). FC_ERR_INTERRUPTED after a clean stop.
 */
FC_API fc_status fc_study_run(const fc_params *p, const char *out,
                              fc_study **st);
FC_API void fc_study_free(fc_study **st);

/**
 * The report stage alone: reads every run's metrics from `out` and writes
 * results.csv, report.md, report.html and figures/. `p` gives the study's
 * rates and geometries.
 */
FC_API fc_status fc_study_report(const fc_params *p, const char *out,
                                 fc_study *st);

#ifdef __cplusplus
}
#endif
#endif
