/**
# cool — transient cooling of every fruit with the flow frozen

The steady study gives, per fruit and per surface triangle, the heat-transfer
coefficient h [W m^-2 K^-1] referenced to the inlet air temperature, and a
mass-transfer coefficient h_m [m s^-1]. With the flow frozen (its velocity
and h field do not change while the fruit cools), each fruit is a solid that
conducts heat,

$$ \rho c_p \, \partial_t T = \nabla\cdot(k \nabla T) + \rho\, q_r(T), $$

with a Robin condition on its surface, per surface element,

$$ -k\, \partial_n T = h\,(T - T_\infty) + L_v\, \dot m''(T), \qquad
   \dot m'' = h_m\,[\rho_{v,s}(T) - \rho_{v,\infty}], $$

where $T_\infty$ is the air temperature the fruit sees (the inlet air, or a
local air temperature from a heat balance of the air through the box),
$\rho_{v,s} = a_w\, p_{sat}(T) M_w / (R T)$ the vapour density at the skin
(saturation times the water activity) and $q_r = a\, e^{bT}$ the respiration
heat [W kg^-1] (T in °C).

Two models (docs/cool.md argues the choice):

- **radial**: the volume-equivalent sphere, vertex-centred finite volumes
  in r, driven by the fruit's area-weighted mean h over its actual area;
- **voxel**: the fruit's own shape on a small Cartesian grid of cut cells
  (volume fractions, centroids and face apertures sampled against the
  star-shaped surface), each surface triangle coupled to the cell below it
  through $A/(1/h + d/k)$ (d: from the cell's centroid to the triangle's
  plane), so that the local distribution of h matters.

Time integration: variable-step BDF2 (first step backward Euler), implicit
and unconditionally stable; the step grows while the mass-average
temperature of every fruit changes by less than `dtheta` of the initial
difference per step. The evaporation and respiration terms are linearised
about the last step (one Newton step per time step). All fruit advance
together, so that the local air temperature can couple them: with the air
balance, each step is solved for air at 0 and 1 °C (it is affine in the air
temperature) and the slabs along the flow are then solved in order.

Outputs: per-fruit histories of the core and mass-average temperature, the
half and seven-eighths cooling times (the times at which the fruit–air
temperature difference falls to 1/2 and 1/8 of its initial value), moisture
loss, and the heat balance (heat removed from the fruit against the time
integral of the surface heat flow, trapezoidal rule).

References: @cite{carslaw1959} (sphere series solution),
@cite{alduchov1996} (saturation vapour pressure), @cite{ramaswamy1981}
(apple flesh properties).
*/
#ifndef FRUITCOOL_COOL_H
#define FRUITCOOL_COOL_H

#include "fruitcool/core.h"
#include "fruitcool/geom.h"
#include "fruitcool/params.h"

#ifdef __cplusplus
extern "C" {
#endif

/** Conduction model inside a fruit. */
typedef enum fc_cool_model {
	FC_COOL_RADIAL = 0, /* volume-equivalent sphere, mean h */
	FC_COOL_VOXEL = 1   /* Cartesian voxels in the fruit's shape, local h */
} fc_cool_model;

/** Air temperature each fruit exchanges with. */
typedef enum fc_cool_air {
	FC_COOL_AIR_INLET = 0,  /* the inlet air, as the steady h assumes */
	FC_COOL_AIR_BALANCE = 1, /* inlet + heat picked up by the air upstream */
	FC_COOL_AIR_CONJUGATE = 2 /* inlet, h from an air solve before every
	                           * step (needs surface_fn) */
} fc_cool_air;

/** Which temperature the cooling times are read from. */
typedef enum fc_cool_basis {
	FC_COOL_BASIS_CORE = 0, /* the thermal centre (the centroid) */
	FC_COOL_BASIS_MEAN = 1  /* the mass-average temperature */
} fc_cool_basis;

/**
 * One fruit as the steady study sees it. Borrowed pointers: the caller
 * keeps them alive during fc_cool_run. Zero-initialise (fc_cool_fruit_init)
 * and fill what you have:
 *
 * - radial model: volume, area, h_mean (and hm_mean), or a mesh (volume,
 *   area and h_mean are then computed from it and tri_h where they are 0);
 * - voxel model: also `mesh` (the placed, closed, star-shaped surface about
 *   `centre`, e.g. from fc_scene_body_mesh) and `tri_h` (one h per mesh
 *   triangle). tri_area, tri_centre and tri_normal are computed from the
 *   mesh when NULL.
 */
typedef struct fc_cool_fruit {
	double volume;    /* [m^3] (0: from mesh) */
	double area;      /* [m^2] (0: from mesh) */
	double mass;      /* [kg] (0: density x volume) */
	double h_mean;    /* area-weighted mean h [W m^-2 K^-1] (0: from tri_h) */
	double hm_mean;   /* mean mass-transfer coefficient [m s^-1] */
	fc_vec3 centre;   /* centroid, thermal centre and star centre [m] */
	int ntri;         /* surface triangles (0: none; = mesh->nt if mesh) */
	const double *tri_h;        /* ntri values of h [W m^-2 K^-1] */
	const double *tri_hm;       /* ntri values of h_m [m s^-1] (NULL: hm_mean) */
	const double *tri_area;     /* ntri areas [m^2] (NULL: from mesh) */
	const fc_vec3 *tri_centre;  /* ntri centroids [m] (NULL: from mesh) */
	const fc_vec3 *tri_normal;  /* ntri outward unit normals (NULL: from mesh) */
	const fc_mesh *mesh;        /* placed surface (voxel model; optional) */
	int id;                     /* caller's id, written to tables (e.g. 1-based body) */
} fc_cool_fruit;

/** Zero every field (id = 0). */
FC_API void fc_cool_fruit_init(fc_cool_fruit *f);

/**
 * The surface of one fruit as a coupling callback sees it: `ns` elements
 * (the mesh's triangles in the voxel model, in mesh order; one element in
 * the radial model), their surface temperatures now, and their h, h_m and
 * (with air = conjugate) the air temperature each exchanges with, which
 * the callback may rewrite: the convective flux of an element is
 * h (T_s - ta).
 */
typedef struct fc_cool_surface {
	int ns;
	const double *ts; /* [°C] */
	double *h;        /* [W m^-2 K^-1] */
	double *hm;       /* [m s^-1] */
	double *ta;       /* [°C]; used with air = conjugate only */
} fc_cool_surface;

/**
 * Called before every time step (first at t = 0), and once after the last
 * (what it writes is then unused), with the surface of each of the `n`
 * fruit: a conjugate coupling solves the air with these surface
 * temperatures and writes back, per element, the air temperature t_a that
 * gives the solved flux with the element's h (air = conjugate), or a new
 * h. Return non-FC_OK to stop the run with that status.
 */
typedef fc_status (*fc_cool_surface_fn)(void *user, double t, int n,
                                        const fc_cool_surface *s);

/** Options of a cooling run (SI units, temperatures in °C). */
typedef struct fc_cool_opts {
	fc_cool_model model;
	fc_cool_air air;
	fc_cool_basis basis;   /* which temperature gives t_half and t_78 */
	double t_initial;      /* uniform initial fruit temperature [°C] */
	double t_air;          /* inlet air temperature [°C] */
	double k;              /* flesh conductivity [W m^-1 K^-1] */
	double cp;             /* flesh specific heat [J kg^-1 K^-1] */
	double rho;            /* flesh density [kg m^-3] */
	int respiration;       /* 1: q_r = resp_a exp(resp_b T) */
	double resp_a;         /* respiration heat at 0 °C [W kg^-1] */
	double resp_b;         /* its temperature coefficient [K^-1] */
	int evaporation;       /* 1: latent heat of the vapour flux */
	double water_activity; /* at the skin [-] */
	double rh;             /* relative humidity of the inlet air [-] */
	double skin_conductance; /* skin mass-transfer conductance [m s^-1], in
	                          * series with h_m (0: no skin resistance) */
	double air_mass_flow;  /* air mass flow through the box [kg s^-1]
	                        * (FC_COOL_AIR_BALANCE) */
	double air_cp;         /* air specific heat [J kg^-1 K^-1] */
	int air_layers;        /* slabs along x for the air balance */
	double theta_end;      /* stop when every fruit's basis theta <= this */
	double t_max;          /* ... or at this time [s] */
	double dt_initial;     /* first step [s] (0: automatic) */
	double dt_max;         /* largest step [s] */
	double dtheta;         /* step control: largest change of any fruit's
	                        * mean theta per step [-] */
	int radial_nodes;      /* radial model: nodes from centre to surface */
	int voxel_n;           /* voxel model: voxels across the largest extent */
	double cg_rtol;        /* voxel model: CG relative tolerance */
	int history_every;     /* keep every n-th step in the histories (1: all) */
	int progress;          /* 1: report progress through fc_progress */
	fc_cool_surface_fn surface_fn; /* NULL: h frozen (the default) */
	void *surface_user;    /* first argument of surface_fn */
} fc_cool_opts;

/** Defaults: apple flesh (Ramaswamy & Tung 1981), 20 °C fruit, 0 °C air. */
FC_API void fc_cool_opts_default(fc_cool_opts *o);

/** Options from the [cooling] section of a case; FC_ERR_ARG on a bad
 * model, air or basis name. */
FC_API fc_status fc_cool_opts_from_params(const fc_params *p, fc_cool_opts *o);

/** Per-fruit results. */
typedef struct fc_cool_fruit_result {
	int id;
	double t_half, t_78;           /* on opts.basis [s] (NaN: not reached) */
	double t_half_core, t_78_core; /* on the core temperature [s] */
	double t_half_mean, t_78_mean; /* on the mass-average temperature [s] */
	double moisture_loss;          /* water evaporated [kg] */
	double heat_removed;           /* m c_p (T0 - T_mean(end)) [J] */
	double heat_surface;           /* integral of the surface heat flow
	                                * (convection + latent) minus respiration [J] */
	double heat_latent;            /* its latent part [J] */
	double heat_respiration;       /* the respiration heat released [J] */
	double balance_error;          /* |removed - surface| / removed */
	double t_core_end, t_mean_end; /* temperatures at the end [°C] */
	double h_mean, volume, area, mass; /* as used */
	double biot;                   /* h_mean R_v / k */
	double air_end;                /* air temperature seen at the end [°C] */
} fc_cool_fruit_result;

/**
 * The result of a run. Histories: `nt` kept times, and per fruit i the
 * core and mean temperatures at index [i * nt + j].
 */
typedef struct fc_cool_result {
	int n;                        /* fruit */
	fc_cool_fruit_result *fruit;  /* n */
	int nt;                       /* kept history times */
	double *time;                 /* nt [s] */
	double *t_core, *t_mean;      /* n * nt [°C] */
	double t_initial, t_air;      /* [°C] */
	int steps;                    /* time steps taken */
	double t_end;                 /* last time [s] */
	double wall_s;                /* wall time of the run [s] */
	int reached;                  /* every fruit reached 7/8 */
	/* box figures, over the fruit that reached 7/8 */
	double t78_max, t78_min, t78_mean, t78_cv; /* [s], cv = sd/mean */
	double t78_spread;            /* (max - min) / mean: heterogeneity index */
	double thalf_mean, thalf_cv;
	double moisture_total;        /* [kg] */
	double balance_error_max;     /* largest per-fruit relative error */
	double balance_error_total;   /* of the sums over all fruit */
	int slowest;                  /* index of the slowest fruit (-1: none) */
	fc_cool_opts opts;            /* as run */
} fc_cool_result;

/**
 * Cool `n` fruit from opts->t_initial until every one reaches theta_end
 * (or t_max). Reports progress through fc_progress when opts->progress.
 * OpenMP over fruit. The caller frees *out with fc_cool_result_destroy.
 * Returns FC_ERR_ARG on inconsistent inputs (no mesh for the voxel model,
 * non-positive volume or h), FC_ERR_DIVERGED if a solve fails,
 * FC_ERR_INTERRUPTED on an interrupt request (no result then).
 */
FC_API fc_status fc_cool_run(const fc_cool_opts *o, int n,
                             const fc_cool_fruit *fruit,
                             fc_cool_result **out);

/** Free a result and set *r to NULL; NULL is allowed. */
FC_API void fc_cool_result_destroy(fc_cool_result **r);

/**
 * Write DIR/cooling_fruit.csv (one row per fruit), DIR/cooling_history.csv
 * (time and each fruit's core and mean temperature) and
 * DIR/cooling_summary.csv (box figures). Creates DIR.
 */
FC_API fc_status fc_cool_write_csv(const fc_cool_result *r, const char *dir);

/**
 * Write DIR/cooling_histories.{png,svg} (core and mean temperatures of the
 * fastest, median and slowest fruit and the box mean) and
 * DIR/cooling_times.{png,svg} (histogram of the 7/8 and half cooling
 * times). FC_ERR_ARG when built without PLplot.
 */
FC_API fc_status fc_cool_figures(const fc_cool_result *r, const char *dir);

/**
 * One-paragraph summary for a report (slowest 7/8 time, mean, CV, spread,
 * moisture loss, heat balance), written into `buf` of size `n`.
 */
FC_API void fc_cool_summary(const fc_cool_result *r, char *buf, size_t n);

/* ---------------------------------------------------------- reference */

/**
 * The series solution of a sphere (radius R, diffusivity alpha = k/(rho c))
 * with uniform h, from a uniform temperature: theta = (T - T_inf)/(T0 -
 * T_inf) at r/R = `rr` and the mass-average, at time t, for Biot number
 * Bi = h R / k, with `nterms` roots of 1 - lambda cot lambda = Bi.
 */
FC_API void fc_cool_sphere_series(double bi, double fo, double rr, int nterms,
                                  double *theta_r, double *theta_mean);

/** The first `n` roots of 1 - lambda cot lambda = Bi (Bi > 0). */
FC_API void fc_cool_sphere_roots(double bi, int n, double *lambda);

/**
 * Time [s] at which the series solution's theta (at rr, or the mass average
 * if rr < 0) falls to `theta` for the sphere (R [m], alpha [m^2 s^-1], Bi).
 */
FC_API double fc_cool_sphere_time(double bi, double R, double alpha, double rr,
                                  double theta);

/** Saturation vapour pressure over water [Pa] at T [°C] (Magnus form,
 * Alduchov & Eskridge 1996). */
FC_API double fc_cool_psat(double t_c);

#ifdef __cplusplus
}
#endif
#endif /* FRUITCOOL_COOL_H */
