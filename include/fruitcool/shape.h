/**
# shape — statistical 3D shape models of fruit

A fruit is a star-shaped body: seen from a centre \f$c\f$ (its centroid)
every ray leaves the body once, so the surface is a radial signature
\f$x(u) = c + r(u)\,u\f$ over unit directions \f$u = (\theta, \varphi)\f$.

**Descriptors.** \f$r\f$ is expanded in real orthonormal spherical
harmonics up to degree \f$L\f$:
\f[ r(u) = \sum_{l=0}^{L} \sum_{m=-l}^{l} c_{lm} Y_{lm}(u), \f]
fitted by linear least squares to the radii measured by ray casting in
\f$N \gg (L+1)^2\f$ near-uniform (Fibonacci) directions. Spherical harmonics,
unlike the 2D Fourier descriptors of @cite{rogge2015}, have no pole
artefacts at the stem and the calyx. Coefficients are in metres; index
\f$l^2 + l + m\f$.

**Statistical model.** Over a population of fitted descriptor vectors the
mean \f$\mu\f$ and covariance \f$\Sigma\f$ are formed and factorised,
\f$\Sigma = F F^T\f$ (Cholesky; principal components truncated at the
numerical rank when \f$\Sigma\f$ is singular, which it is when there are
fewer shapes than descriptors). New shapes are drawn as
\f$c = \mu + F z\f$, \f$z \sim N(0, I)\f$ — the covariance decomposition
method of @cite{rubinstein1981}. A sample with \f$r \le 0\f$ somewhere, or
whose volume, aspect ratio, area per volume or minimum radius lies outside
the range of the training population, is rejected and redrawn from the
same random stream.

**Frames.** A shape's frame has its origin at the centre of the fitted
signature and \f$z\f$ along the stem–calyx axis, stem up.

**Meshes.** A subdivided icosahedron displaced radially: closed,
manifold, outward, and star-shaped by construction.

**Radial lookup table.** A cube map of \f$r\f$ and its derivatives with
bicubic Hermite interpolation gives \f$r(u)\f$ and \f$\nabla r\f$ in tens of
nanoseconds, for the DEM contact and the immersed boundaries.
*/
#ifndef FRUITCOOL_SHAPE_H
#define FRUITCOOL_SHAPE_H

#include "fruitcool/core.h"
#include "fruitcool/geom.h"

#ifdef __cplusplus
extern "C" {
#endif

/* ------------------------------------------------------------------ spherical harmonics */

/** Number of real SH functions up to degree L: (L+1)^2. */
static inline int fc_sh_count(int degree) { return (degree + 1) * (degree + 1); }
/** Index of (l, m), -l <= m <= l. */
static inline int fc_sh_index(int l, int m) { return l * l + l + m; }

/** Evaluate all real orthonormal SH up to `degree` at unit direction u. */
FC_API void fc_sh_basis(int degree, fc_vec3 u, double *y);

/** Near-uniform unit directions on the sphere (Fibonacci lattice). */
FC_API void fc_sphere_fibonacci(int n, fc_vec3 *dirs);

/**
 * Least-squares fit of SH coefficients to `nrhs` radial signatures sampled
 * at the same `n` directions. `r` is n x nrhs, column j contiguous
 * (r[j*n + i]); `coef` receives (L+1)^2 x nrhs the same way. Requires
 * n >= (L+1)^2. LAPACK's QR least squares (dgels).
 */
FC_API fc_status fc_sh_fit(int degree, const fc_vec3 *dirs, int n,
                           const double *r, int nrhs, double *coef);

/**
 * A least-squares projector onto degree-L SH for a fixed set of n Fibonacci
 * directions: the pseudo-inverse is formed once, so that fitting many
 * signatures sampled at the same directions costs one matrix-vector
 * product each.
 */
typedef struct fc_sh_projector {
	int degree, n;
	fc_vec3 *dirs; /* n Fibonacci directions */
	double *pinv;  /* (L+1)^2 x n, row-major */
} fc_sh_projector;

FC_API fc_status fc_sh_projector_create(int degree, int n,
                                        fc_sh_projector **out);
FC_API void fc_sh_projector_destroy(fc_sh_projector **p);
/** coef = pinv r, r sampled at p->dirs. */
FC_API void fc_sh_projector_apply(const fc_sh_projector *p, const double *r,
                                  double *coef);

/* ------------------------------------------------------------------ shapes */

/** One shape: SH coefficients of its radial function [m]. Owns coef. */
typedef struct fc_shape {
	int degree;
	double *coef; /* fc_sh_count(degree) */
} fc_shape;

FC_API fc_status fc_shape_create(int degree, fc_shape **out);
FC_API void fc_shape_destroy(fc_shape **s);
/** r(u) [m] at unit direction u. */
FC_API double fc_shape_radius(const fc_shape *s, fc_vec3 u);
/** Exact volume (1/3) \oint r^3 dΩ by Gauss quadrature [m^3]. */
FC_API double fc_shape_volume(const fc_shape *s);
/** Minimum and maximum of r over a fine set of directions [m]. */
FC_API void fc_shape_radius_range(const fc_shape *s, double *rmin,
                                  double *rmax);

/** Mesh of the shape: icosahedron subdivided `level` times (10 4^L + 2
 * vertices), displaced radially. FC_ERR_ARG if r <= 0 anywhere on it. */
FC_API fc_status fc_shape_mesh(const fc_shape *s, int level, fc_mesh **out);

/** A sphere of radius r [m] about the origin, icosphere of `level`. */
FC_API fc_status fc_shape_mesh_sphere(double r, int level, fc_mesh **out);

/** Unit icosphere of subdivision `level` (shared vertices). */
FC_API fc_status fc_icosphere(int level, fc_mesh **out);

/* ------------------------------------------------------------------ signature and fitting */

/**
 * Radial signature of a closed mesh seen from `centre`: r[i] is the
 * distance to the surface along dirs[i]. FC_ERR_ARG, naming `name`, when a
 * ray leaves the surface more than once (not star-shaped about the centre)
 * or never (centre outside or mesh open).
 */
FC_API fc_status fc_shape_signature(const fc_mesh *m, fc_vec3 centre,
                                    const fc_vec3 *dirs, int n, double *r,
                                    const char *name);

typedef enum fc_orient {
	FC_ORIENT_PRINCIPAL, /* principal axes of inertia, sign conventions */
	FC_ORIENT_AXIS,      /* the given stem-calyx axis becomes +z */
	FC_ORIENT_NONE       /* keep the mesh's own axes */
} fc_orient;

typedef struct fc_shape_fit_opts {
	int degree;       /* SH degree L */
	int directions;   /* ray directions, >= (L+1)^2 */
	fc_orient orient;
	fc_vec3 axis;     /* stem-calyx axis for FC_ORIENT_AXIS (stem end) */
	int keep_origin;  /* 1: fit about the mesh origin, not its centroid */
} fc_shape_fit_opts;

/** Defaults from the [shape] parameters (degree, directions; principal). */
FC_API fc_shape_fit_opts fc_shape_fit_opts_default(void);

typedef struct fc_shape_fit_stats {
	double rms_error;  /* RMS of r_fit - r over the fit directions [m] */
	double max_error;  /* max |r_fit - r| [m] */
	double r_max;      /* max r [m] */
	double volume_mesh; /* volume of the input mesh [m^3] */
	double volume_fit;  /* volume of the fitted shape [m^3] */
	fc_vec3 centroid;  /* of the input mesh, in its coordinates */
	fc_mat3 frame;     /* columns: the shape's x, y, z axes in mesh coords */
} fc_shape_fit_stats;

/**
 * Fit a shape to a closed, star-shaped mesh (a scan). The mesh is moved to
 * its centroid and rotated into the shape frame first. `name` appears in
 * error messages. `st` may be NULL. The caller owns *out.
 */
FC_API fc_status fc_shape_fit_mesh(const fc_mesh *m,
                                   const fc_shape_fit_opts *o,
                                   const char *name, fc_shape **out,
                                   fc_shape_fit_stats *st);

/**
 * The rotation that takes mesh coordinates (about the centroid) into the
 * shape frame, as the matrix whose columns are the frame axes in mesh
 * coordinates. Principal axes: z is the axis whose moment of inertia
 * differs most from the other two (the axis of near-symmetry of a fruit);
 * x has the smaller remaining moment; signs make the third moments along
 * z negative (the wide end, the stem end of a conical apple, up) and
 * along x positive; the frame is right-handed.
 */
FC_API fc_status fc_shape_frame(const fc_mesh *m, const fc_shape_fit_opts *o,
                                fc_vec3 *centroid, fc_mat3 *frame);

/* ------------------------------------------------------------------ metrics */

/** Size and shape descriptors of a fruit mesh (SI). */
typedef struct fc_shape_metrics {
	double volume;  /* [m^3] */
	double area;    /* [m^2] */
	double deq;     /* volume-equivalent diameter (6V/pi)^(1/3) [m] */
	double dsauter; /* Sauter diameter 6V/A [m] */
	double height;  /* extent along the frame's z (stem-calyx) axis [m] */
	double width;   /* largest caliper width perpendicular to z [m] */
	double aspect;  /* height / width */
	double area_per_volume; /* A/V [1/m] */
	double mass;    /* at the given density [kg] */
	double r_min, r_max; /* vertex distances from the frame origin [m] */
	fc_vec3 centroid;
} fc_shape_metrics;

/** Metrics of a closed mesh in its shape frame (z = stem-calyx axis). */
FC_API fc_status fc_shape_metrics_of_mesh(const fc_mesh *m, double density,
                                          fc_shape_metrics *out);

typedef enum fc_equiv {
	FC_EQUIV_VOLUME, /* same volume: d = (6V/pi)^(1/3) */
	FC_EQUIV_SAUTER  /* same area per volume: d = 6V/A */
} fc_equiv;

/** Parse "volume" or "sauter". */
FC_API fc_status fc_equiv_parse(const char *s, fc_equiv *e);
/** Radius [m] of the equivalent sphere of a fruit. */
FC_API double fc_shape_equiv_radius(const fc_shape_metrics *mt, fc_equiv e);

/* ------------------------------------------------------------------ statistical model */

/** Mean, sd and range of one quantity over the training population. */
typedef struct fc_stat_range {
	double mean, sd, min, max;
} fc_stat_range;

FC_API fc_stat_range fc_stat_range_of(const double *x, int n);

typedef struct fc_shape_model {
	char cultivar[64];
	int synthetic;          /* 1: trained on synthetic shapes, not scans */
	char provenance[1024];  /* how and from what it was made (one line) */
	int degree;
	int ncoef;              /* (degree+1)^2 */
	int ncomp;              /* columns of the factor */
	char factorisation[16]; /* "cholesky" or "pca" */
	double density;         /* fruit density [kg m^-3] */
	double *mean;           /* ncoef */
	double *factor;         /* ncoef x ncomp, row-major: factor[i*ncomp+k] */
	double variance_kept;   /* fraction of the total variance in the factor */
	int ntrain;
	fc_stat_range volume, area_per_volume, aspect, height, width, deq, r_min;
} fc_shape_model;

typedef struct fc_shape_model_opts {
	char cultivar[64];
	double density;        /* [kg m^-3] */
	int synthetic;
	const char *provenance;
	double pca_rank_tol;   /* eigenvalues below tol * largest are dropped */
	int force_pca;         /* 1: PCA even when Cholesky would succeed */
} fc_shape_model_opts;

FC_API fc_shape_model_opts fc_shape_model_opts_default(void);

/**
 * Build a model from `n` descriptor vectors (coef[j*ncoef ...], one shape
 * after another) and their metrics (for the training ranges).
 */
FC_API fc_status fc_shape_model_build(int degree, const double *coef, int n,
                                      const fc_shape_metrics *metrics,
                                      const fc_shape_model_opts *o,
                                      fc_shape_model **out);
FC_API void fc_shape_model_destroy(fc_shape_model **m);

/** Write the versioned text model file (.shm), atomically. */
FC_API fc_status fc_shape_model_write(const fc_shape_model *m,
                                      const char *path);
/** Read a .shm file; errors name the file and line. */
FC_API fc_status fc_shape_model_read(const char *path, fc_shape_model **out);
/**
 * A built-in cultivar by name ("braeburn": data/models/braeburn.shm, looked
 * up in $FRUITCOOL_DATA, the source tree and the install prefix) or a path.
 */
FC_API fc_status fc_shape_model_load(const char *name_or_path,
                                     fc_shape_model **out);
/** Where a built-in model file is; FC_ERR_IO when not found. */
FC_API fc_status fc_shape_model_locate(const char *name, char *path,
                                       size_t n);

/** The mean shape of the model. */
FC_API fc_status fc_shape_model_mean(const fc_shape_model *m,
                                     fc_shape **out);

typedef struct fc_sample_stats {
	int draws;     /* candidates drawn */
	int rejected;  /* of which rejected */
	int rej_radius, rej_volume, rej_aspect, rej_apv, rej_rmin;
} fc_sample_stats;

/**
 * Draw shape `id` of generator `seed`: c = mu + F z, redrawn until it
 * passes the checks (at most 1000 tries: FC_ERR_DIVERGED). The stream
 * depends only on (seed, id). `level` is the mesh resolution; the accepted
 * mesh (in the shape frame, origin at the shape centre) and its metrics are
 * returned when `mesh` / `mt` are not NULL. `st` accumulates counts.
 */
FC_API fc_status fc_shape_model_sample(const fc_shape_model *m, uint64_t seed,
                                       uint64_t id, int level,
                                       fc_shape **shape, fc_mesh **mesh,
                                       fc_shape_metrics *mt,
                                       fc_sample_stats *st);

/* ------------------------------------------------------------------ shape databases */

typedef struct fc_shape_db_opts {
	int count;
	uint64_t seed;
	int level;             /* mesh resolution */
	int write_meshes;      /* 1: DIR/NNNN.stl */
} fc_shape_db_opts;

typedef struct fc_shape_db_stats {
	int count;
	fc_sample_stats sampling;
	fc_stat_range volume, deq, mass, aspect, area_per_volume, height, width;
	double wall_s;
} fc_shape_db_stats;

/**
 * Generate a database into `dir`: NNNN.stl (meshes re-centred on their
 * centroid, z up the stem-calyx axis), shapes.csv and model.shm. Shows
 * progress; stops with FC_ERR_INTERRUPTED on an interrupt.
 */
FC_API fc_status fc_shape_db_generate(const fc_shape_model *m,
                                      const fc_shape_db_opts *o,
                                      const char *dir, fc_shape_db_stats *st);

/** A shape database read back: meshes and their table. */
typedef struct fc_shape_db {
	int n;
	fc_mesh **mesh;         /* n meshes, centroid at the origin [m] */
	fc_shape_metrics *mt;   /* from the meshes (recomputed on reading) */
	double density;         /* of the database's model [kg m^-3] */
	char cultivar[64];
	char dir[4096];
} fc_shape_db;

/**
 * Read a database written by fc_shape_db_generate (or by hand: shapes.csv
 * with at least the columns id and stl, and the STL files it names; the
 * density comes from model.shm when present, else `density`). Errors name
 * the file and line. The caller frees with fc_shape_db_destroy.
 */
FC_API fc_status fc_shape_db_load(const char *dir, double density,
                                  fc_shape_db **out);
FC_API void fc_shape_db_destroy(fc_shape_db **db);

/* ------------------------------------------------------------------ the synthetic cultivar */

/**
 * Parameters of the synthetic apple population used in place of CT scans
 * (see docs/shape.md): each is drawn per fruit from N(mean, sd).
 */
typedef struct fc_synth_apple {
	double deq_mean, deq_sd;         /* volume-equivalent diameter [m] */
	double flat_mean, flat_sd;       /* polar/equatorial semi-axis ratio */
	double taper_mean, taper_sd;     /* conicity: wider at the stem end */
	double stem_depth_mean, stem_depth_sd;   /* relative cavity depth */
	double stem_width_mean, stem_width_sd;   /* cavity half-angle [rad] */
	double calyx_depth_mean, calyx_depth_sd;
	double calyx_width_mean, calyx_width_sd;
	double lobe_mean, lobe_sd;       /* five-fold lobing amplitude */
	double asym_sd;                  /* low-order random asymmetry */
	double density;                  /* [kg m^-3] */
} fc_synth_apple;

/** The synthetic Braeburn population (docs/shape.md gives the sources). */
FC_API fc_synth_apple fc_synth_braeburn(void);

/** Closed mesh of synthetic apple `id` of population `seed`. */
FC_API fc_status fc_synth_apple_mesh(const fc_synth_apple *p, uint64_t seed,
                                     uint64_t id, int level, fc_mesh **out);

/**
 * Train a model on `count` synthetic apples (meshed at `level`, fitted like
 * scans along their known stem-calyx axis). Deterministic: the same inputs
 * give the same model file, byte for byte. `metrics` (may be NULL) receives
 * the training metrics (count entries, caller allocates).
 */
FC_API fc_status fc_synth_train(const fc_synth_apple *p, const char *cultivar,
                                int count, uint64_t seed, int degree,
                                fc_shape_metrics *metrics,
                                fc_shape_model **out);

/* ------------------------------------------------------------------ radial lookup table */

/**
 * Cube map of r(u): six faces of (n+1)^2 nodes with r, r_s, r_t, r_st in the
 * face coordinates (s, t) = (u_b, u_c) / |u_a|. Bicubic Hermite interpolation.
 */
typedef struct fc_radial_lut {
	int n;
	double *val;  /* 6 (n+1)^2 nodes x 4 values (r, r_s, r_t, r_st) */
	double r_min, r_max;
} fc_radial_lut;

typedef double (*fc_radial_fn)(void *user, fc_vec3 u);

/** Tabulate any radial function (evaluated at 6 (n+3)^2 directions). */
FC_API fc_status fc_radial_lut_create(int n, fc_radial_fn fn, void *user,
                                      fc_radial_lut **out);
/** Tabulate a shape's SH radial function. */
FC_API fc_status fc_radial_lut_from_shape(const fc_shape *s, int n,
                                          fc_radial_lut **out);
/** Tabulate a closed star-shaped mesh by ray casting from `centre`. */
FC_API fc_status fc_radial_lut_from_mesh(const fc_mesh *m, fc_vec3 centre,
                                         int n, const char *name,
                                         fc_radial_lut **out);
FC_API void fc_radial_lut_destroy(fc_radial_lut **l);

/**
 * r at the direction of x (x != 0, any length), and, if `grad` is not NULL,
 * the gradient of x -> r(x/|x|) with respect to x. Thread-safe.
 */
FC_API double fc_radial_lut_eval(const fc_radial_lut *l, fc_vec3 x,
                                 fc_vec3 *grad);

#ifdef __cplusplus
}
#endif
#endif
