/* Private declarations of the DEM. */
#ifndef FC_DEM_IMPL_H
#define FC_DEM_IMPL_H

#include "fruitcool/dem.h"

#define DEM_NBR 6          /* neighbours per surface node (zones) */
#define DEM_MAX_ZONES 8    /* contact zones per pair and direction */
#define DEM_REFINE_MAX 20  /* refinement steps of a contact point */
#define DEM_REFINE_TOL 1e-6 /* converged when a step turns u less [rad] */
#define DEM_HIST_TOL 1e-3  /* a contact moves less than this per step [m] */
#define DEM_SAME_MAX 2e-4  /* refined maxima closer than this are one [m] */
#define DEM_TIE 0.05       /* maxima this close in relative depth share weight */

/* A body template: a database shape or a sphere, in its principal frame
 * about its centroid. */
typedef struct dem_shape {
	int sphere;
	double radius;       /* sphere radius [m] */
	fc_radial_lut *lut;  /* r(u) in the body frame (non-spheres) */
	int nn;              /* surface nodes */
	fc_vec3 *node;       /* positions in the body frame [m] */
	fc_vec3 *node_u;     /* their unit directions */
	int *nbr;            /* nn x DEM_NBR neighbour indices */
	double volume, area; /* [m^3], [m^2] */
	double r_min, r_max, r_eq;
	fc_vec3 inertia;     /* principal moments for unit density [m^5] */
	fc_quat q_mesh;      /* body -> mesh frame: x_mesh = R(q_mesh) x_b + c_mesh */
	fc_vec3 c_mesh;      /* centroid in mesh coordinates */
} dem_shape;

/* A contact between body a and body b (b >= 0) or wall (b < 0). */
typedef struct dem_contact {
	uint64_t key;  /* (a << 32) | code(b); sorted */
	int a, b;      /* b: body, or -1 - w for wall plane w, -100 - w rims */
	int side;      /* the surface point lies on a (0) or on b (1) */
	fc_vec3 uw;    /* refined direction, in the frame of that body */
	fc_vec3 xi;    /* tangential spring [m], world */
	fc_vec3 mr;    /* rolling-resistance spring torque on a [N m], world */
	fc_vec3 md;    /* its viscous part (not history) */
	fc_vec3 x, n;  /* contact point; normal (force on a along +n) */
	double depth;
	double w;      /* weight of a zone close to a deeper one, in (0, 1] */
	fc_vec3 f;     /* force on a */
} dem_contact;

/* Per-thread scratch of the narrow phase. */
typedef struct dem_scratch {
	int cap;
	int *mark;      /* node -> zone + 1, or 0 */
	int *stack;
	double *phi;    /* per node */
	int *pen;       /* penetrating nodes */
} dem_scratch;

/* A candidate zone found by a scan or a warm start. */
typedef struct dem_zone {
	int side;
	fc_vec3 uw;
	fc_vec3 x, n;
	double depth, w;
} dem_zone;

struct fc_dem {
	fc_dem_opts o;
	fc_package *pkg;
	double g;
	double lid_z;         /* inner face of the lid, +inf when absent */
	double damping;       /* local damping in force (0: off) */
	double dt, dt_r, dt_h;
	double t;
	long steps;
	int forces_valid; /* f, tq belong to the current state */
	/* templates */
	fc_sh_projector *proj; /* fits the contact surface of each mesh */
	int nshape, cap_shape;
	dem_shape *shape;
	/* bodies, structure of arrays */
	int n, cap;
	int *sh;
	double *m;
	fc_vec3 *inv_i;       /* 1 / principal moments */
	fc_vec3 *x, *v, *L;   /* centroid, velocity, world angular momentum */
	fc_quat *q;           /* body frame -> world */
	fc_vec3 *f, *tq;      /* force, torque */
	/* hole rims per wall: points and their loop structure */
	int nrim[FC_WALL_COUNT];
	fc_vec3 *rim[FC_WALL_COUNT];
	int *rim_loop[FC_WALL_COUNT]; /* first index of the loop of point i */
	int *rim_len[FC_WALL_COUNT];  /* length of that loop */
	/* contacts: last step (sorted by key) and the public view */
	int nc, cap_c;
	dem_contact *c;
	int nout, cap_out;
	fc_dem_contact *out;
	/* scratch */
	int nthreads;
	dem_scratch *scr;
	/* candidate pairs of the broad phase */
	int np, cap_p;
	int *pa, *pb;
	int *cell_head, *cell_next, ncell;
	/* per-pair results before the serial gather */
	int cap_res;
	dem_contact *res;     /* cap_res entries, DEM_MAX_ZONES per pair */
	int *nres;
};

/* Narrow phase: contacts of body a with body b; history `old` (n_old
 * entries with this key, may be 0). Writes up to DEM_MAX_ZONES contacts. */
int fc_dem_pair_contacts(fc_dem *d, dem_scratch *s, int a, int b,
                         const dem_contact *old, int n_old, int full,
                         dem_contact *out);
/* Contacts of body a with wall w (plane and rims). */
int fc_dem_wall_contacts(fc_dem *d, dem_scratch *s, int a, int w,
                         const dem_contact *old, int n_old, int full,
                         dem_contact *out);
/* Apply the contact law to c (its geometry set), using history c->xi. */
void fc_dem_contact_force(fc_dem *d, dem_contact *c);
/* Scratch for `nn` nodes. */
fc_status fc_dem_scratch_reserve(dem_scratch *s, int nn);
/* Signed distance of world point x to body i (first-order, radial level
 * set) and the outward unit normal. */
double fc_dem_phi(const fc_dem *d, int i, fc_vec3 x, fc_vec3 *n);
/* The inner face of wall w (for the lid, at the current lid height). */
int fc_dem_wall_plane(const fc_dem *d, int w, fc_vec3 *n, double *c);
/* Angular velocity of body i. */
fc_vec3 fc_dem_omega(const fc_dem *d, int i);
/* Bound on the speed of body i's surface points: |v| + |omega| r_max. */
double fc_dem_surface_speed(const fc_dem *d, int i);

#endif
