/**
# dem — discrete-element packing of non-spherical fruit

Rigid fruit fall by gravity into a package and settle. Each fruit is a
star-shaped body (a shape of the database) or a sphere.

**Contact geometry** (docs/contact-method.md, the radial level set): the
surface nodes of body A are looked up in the radial function of body B,
\f$F_B(x) = |x| - r_B(x/|x|)\f$ in B's frame, with the first-order signed
distance \f$\phi = F/|\nabla F|\f$; the same with A and B swapped.
Penetrating nodes form zones (connected through the node neighbour graph);
the deepest node of each zone is refined to the continuous deepest point
along the common normal; each zone is one Hertz–Mindlin contact with depth
\f$\delta = -\phi_B(x^*)\f$, normal \f$n = \nabla F_B/|\nabla F_B|\f$ and
contact point \f$x^* + \tfrac{\delta}{2} n\f$. Walls are planes with holes:
fruit nodes against the inner face where they do not project into a hole,
and points sampled along the hole rims against the fruit's \f$\phi\f$.
Spheres use the exact geometry.

**Contact law** (Hertz–Mindlin with the damping of LIGGGHTS' `hertz`):
\f$k_n = \tfrac43 E^*\sqrt{R^*\delta}\f$, \f$S_n = 2E^*\sqrt{R^*\delta}\f$,
\f$F_n = k_n\delta - \gamma_n v_n \ge 0\f$,
\f$\gamma_n = -2\sqrt{5/6}\,\beta\sqrt{S_n m^*}\f$,
\f$\beta = \ln e/\sqrt{\ln^2 e + \pi^2}\f$; tangential spring
\f$k_t = 8G^*\sqrt{R^*\delta}\f$ with history, the same damping form and the
Coulomb cap \f$\mu F_n\f$. \f$R^*\f$ from the volume-equivalent radii.
Rolling resistance (the elastic-plastic spring-dashpot model C of
@cite{ai2011}, LIGGGHTS' `epsd`): a torque spring on the relative rolling
rotation, \f$k_r = 2.25\,\mu_r^2 R^{*2} k_n\f$, capped at
\f$\mu_r R^* F_n\f$, with viscous damping of ratio \f$\eta_r\f$ below the
cap. A rigid convex body rocking on a rigid plane loses no energy
otherwise, and real fruit do.

**Integration.** Velocity Verlet for translation; for rotation the world
angular momentum is kicked by the torque and the free rotation is split
into exact rotations about the principal axes (symplectic, conserves
\f$|L|\f$ exactly and the energy without drift); unit quaternions.

**Filling.** Fruit drawn at random (seeded) from the database, random
orientations, placed on a jittered lattice above the box, dropped and
settled; settled means kinetic energy per fruit and the fastest surface
speed below their limits on consecutive checks. Optionally a lid is then
lowered and the pack re-settled.
*/
#ifndef FRUITCOOL_DEM_H
#define FRUITCOOL_DEM_H

#include "fruitcool/core.h"
#include "fruitcool/geom.h"
#include "fruitcool/package.h"
#include "fruitcool/params.h"
#include "fruitcool/shape.h"

#ifdef __cplusplus
extern "C" {
#endif

/** Contact material (SI). */
typedef struct fc_dem_material {
	double density;     /* fruit density [kg m^-3] */
	double E, nu;       /* fruit Young's modulus [Pa], Poisson ratio */
	double E_wall, nu_wall; /* package board */
	double restitution; /* normal coefficient of restitution (0, 1] */
	double mu_ff, mu_fw; /* friction fruit-fruit, fruit-wall */
	double mu_roll;     /* rolling friction coefficient */
	double eta_roll;    /* viscous damping ratio of rolling resistance */
} fc_dem_material;

/** Options of a DEM run (defaults from the [packing] parameters). */
typedef struct fc_dem_opts {
	fc_dem_material mat;
	double gravity;       /* [m s^-2], acts along -z */
	double dt;            /* time step [s]; 0: chosen from Rayleigh/Hertz */
	double t_max;         /* cap on simulated time [s] */
	int nodes;            /* surface nodes per fruit */
	int lut_size;         /* cube-map cells per face edge */
	int sh_degree;        /* SH degree of the contact surface */
	double settle_ke;     /* kinetic energy per fruit [J] */
	double settle_speed;  /* fastest surface speed [m s^-1] */
	int settle_checks;    /* consecutive checks */
	double check_interval; /* [s] */
	double t_min;         /* no settling check before [s] */
	double gap;           /* clearance of the insertion lattice [m] */
	double lid_speed;     /* [m s^-1] */
	int rescan;           /* full node scan every this many steps */
	int lid_rescan;       /* ... under the lid (0: rescan) */
	double settle_damping; /* Cundall local damping of the settling phase */
} fc_dem_opts;

/** Options from a case file's [packing] section. */
FC_API fc_status fc_dem_opts_from_params(const fc_params *p, fc_dem_opts *o);
FC_API fc_dem_opts fc_dem_opts_default(void);
/** Check a material: FC_ERR_ARG naming the bad value. */
FC_API fc_status fc_dem_material_check(const fc_dem_material *m);

typedef struct fc_dem fc_dem;

/** Create an empty system in a package (copied). */
FC_API fc_status fc_dem_create(const fc_dem_opts *o, const fc_package *pkg,
                               fc_dem **out);
FC_API void fc_dem_destroy(fc_dem **d);

/**
 * Add a body template from a closed star-shaped mesh about its centroid
 * (a database shape). Returns its index. Mass properties are exact for the
 * mesh; the body frame is its principal frame. The contact surface is the
 * degree-`sh_degree` spherical-harmonic fit of the mesh's radial signature,
 * tabulated: smooth, so that the facets of the mesh do not create spurious
 * contact points.
 */
FC_API fc_status fc_dem_add_shape(fc_dem *d, const fc_mesh *m,
                                  const char *name, int *index);
/** Add n templates at once (built in parallel); the first index is
 * returned. Deterministic: the same as n calls of fc_dem_add_shape. */
FC_API fc_status fc_dem_add_shapes(fc_dem *d, const fc_mesh *const *m, int n,
                                   int *first);
/** Add a sphere template of radius r [m]. */
FC_API fc_status fc_dem_add_sphere_shape(fc_dem *d, double r, int *index);

/**
 * Add a body of template `shape` with its centroid at c, orientation q of
 * the template's *mesh* frame in the world, velocity v.
 */
FC_API fc_status fc_dem_add_body(fc_dem *d, int shape, fc_vec3 c, fc_quat q,
                                 fc_vec3 v, int *index);

/** Time step in use [s], and the Rayleigh and Hertz times it came from. */
FC_API double fc_dem_dt(const fc_dem *d, double *dt_rayleigh,
                        double *dt_hertz);
/** Set the time step from the current bodies and an impact speed [m/s]. */
FC_API fc_status fc_dem_choose_dt(fc_dem *d, double v_impact);

/** Advance n steps. FC_ERR_DIVERGED (with the body named) on NaN or a body
 * leaving the domain. */
FC_API fc_status fc_dem_step(fc_dem *d, int n);

/** Body state (centroid, mesh-frame orientation, velocity, angular
 * velocity). */
typedef struct fc_dem_body {
	int shape;
	fc_vec3 c, v, w;
	fc_quat q;
	double mass, radius_eq, r_max;
} fc_dem_body;

FC_API int fc_dem_count(const fc_dem *d);
FC_API void fc_dem_get_body(const fc_dem *d, int i, fc_dem_body *b);
/** Overwrite the velocity and angular velocity of body i. */
FC_API void fc_dem_set_velocity(fc_dem *d, int i, fc_vec3 v, fc_vec3 w);
/** Simulated time [s] and steps taken. */
FC_API double fc_dem_time(const fc_dem *d, long *steps);
/** Total kinetic energy [J] and the fastest surface-point speed [m/s]. */
FC_API double fc_dem_kinetic(const fc_dem *d, double *max_surface_speed);
/** Total angular momentum about the origin and translational momentum. */
FC_API void fc_dem_momentum(const fc_dem *d, fc_vec3 *p, fc_vec3 *l);
/** Gravity on/off (for verification of free motion). */
FC_API void fc_dem_set_gravity(fc_dem *d, double g);

/** One contact, as seen after the last step. */
typedef struct fc_dem_contact {
	int a, b;      /* bodies; b < 0: wall -1 - w; b <= -100: rim of wall */
	double depth;  /* [m] */
	fc_vec3 n;     /* unit normal, force on a along +n */
	fc_vec3 x;     /* contact point */
	fc_vec3 f;     /* total contact force on a [N] */
} fc_dem_contact;

/** Contacts of the last step (borrowed; valid until the next step). */
FC_API const fc_dem_contact *fc_dem_contacts(const fc_dem *d, int *n);

/**
 * Contact geometry between two placed bodies, for tests: the deepest
 * overlap (depth > 0 when they overlap), the normal (from b to a) and the
 * contact point, computed as in the time loop. Returns the number of
 * contact zones found.
 */
FC_API int fc_dem_pair_geometry(fc_dem *d, int a, int b, double *depth,
                                fc_vec3 *n, fc_vec3 *x);

/**
 * Local (Cundall) damping from now on: each component of the force and
 * torque on a body is reduced by `lambda` times its magnitude against the
 * body's motion (0 turns it off). A numerical device of quasi-static
 * settling: it acts only on net forces, so it leaves static equilibria
 * alone and stills the small residual motions of a settled pack.
 */
FC_API void fc_dem_set_damping(fc_dem *d, double lambda);

/** The lid: present at height z (inner face) or absent (z = +inf). */
FC_API void fc_dem_set_lid(fc_dem *d, double z);

/** Options of a filling run. */
typedef struct fc_fill_opts {
	int count;
	uint64_t seed;
	int lid;             /* lower a lid after settling */
} fc_fill_opts;

typedef struct fc_fill_stats {
	int settled;         /* 1: the settling criteria held */
	double t_settle;     /* simulated time [s] */
	long steps;
	double wall_s;
	double dt, dt_rayleigh, dt_hertz;
} fc_fill_stats;

/**
 * Fill the package with `count` fruit drawn from the templates (uniformly,
 * seeded), random orientations, on a lattice above the box; drop, settle,
 * and lower the lid if asked. Shows progress; FC_ERR_INTERRUPTED on an
 * interrupt (the state so far is kept in d).
 */
FC_API fc_status fc_dem_fill(fc_dem *d, const fc_fill_opts *o,
                             fc_fill_stats *st);

/**
 * Only the placement of fc_dem_fill: `count` bodies drawn from the
 * templates on the jittered lattice above the box, at rest (to export the
 * same job to another DEM code).
 */
FC_API fc_status fc_dem_place(fc_dem *d, const fc_fill_opts *o);

/** Run until settled (or t_max); *settled tells which. */
FC_API fc_status fc_dem_settle(fc_dem *d, int *settled);

/* ------------------------------------------------------------------ analysis */

typedef struct fc_packing_stats {
	int count;
	double fill_mean, fill_top;   /* mean free-surface height, top of the
	                                 highest fruit, above the inner floor [m] */
	double v_inner;               /* inner volume of the package [m^3] */
	double v_fruit, a_fruit;      /* total fruit volume and area */
	double solid_box, solid_fill, solid_core;  /* solid fractions */
	double err_fill, err_core;    /* their standard errors (Monte Carlo) */
	double coordination;          /* fruit-fruit contacts per fruit */
	double wall_contacts;         /* fruit-wall contacts per fruit */
	double max_overlap;           /* [m] */
	double max_overlap_rel;       /* / d_eq */
} fc_packing_stats;

/** Porosity, fill height, coordination of the current state. `samples`
 * Monte Carlo points (seeded) estimate the fractions of sub-volumes. */
FC_API fc_status fc_dem_analyse(fc_dem *d, int samples, uint64_t seed,
                                fc_packing_stats *st);

/** Non-zero when x is inside body i. */
FC_API int fc_dem_inside_body(const fc_dem *d, int i, fc_vec3 x);

#ifdef __cplusplus
}
#endif
#endif
