/**
# package — boxes, bins and trays with vent holes

A package is a set of flat walls. Each wall is a board slab of thickness
\f$t\f$ behind its inner face, the plane \f$n \cdot x = c\f$ with \f$n\f$ the
unit normal pointing into the package, limited to a rectangle of the face,
and pierced by holes: rectangles, circles and stadium slots (a rectangle
with semicircular ends), placed in the wall's own 2-D coordinates
\f$(u, v)\f$ on the face. The same object serves the DEM (contact of fruit
with the inner faces and the hole rims) and the CFD (solid cells, wall
distance), so it answers exact inside and signed-distance queries.

Coordinates: x along the airflow (the package's length), y across, z up;
the outer box spans [lo, hi]. The walls are, in order, x-, x+, y-, y+, the
floor (z-) and the lid (z+, present only when the package is closed).

| wall | inward normal | u | v |
| --- | --- | --- | --- |
| x- / x+ | +x / -x | y | z |
| y- / y+ | +y / -y | x | z |
| floor / lid | +z / -z | x | y |

(u, v) are measured from the outer box corner `lo`, in metres.
*/
#ifndef FRUITCOOL_PACKAGE_H
#define FRUITCOOL_PACKAGE_H

#include "fruitcool/core.h"
#include "fruitcool/geom.h"
#include "fruitcool/params.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum fc_hole_shape {
	FC_HOLE_RECT,   /* w x h rectangle */
	FC_HOLE_CIRCLE, /* diameter w */
	FC_HOLE_SLOT    /* stadium: overall length w, width h (end radius h/2) */
} fc_hole_shape;

typedef struct fc_hole {
	fc_hole_shape shape;
	double u, v;  /* centre on the face [m] */
	double w, h;  /* sizes [m], see fc_hole_shape */
	double angle; /* rotation of the hole's long axis from u [rad] */
} fc_hole;

enum { FC_WALL_XLO, FC_WALL_XHI, FC_WALL_YLO, FC_WALL_YHI, FC_WALL_FLOOR,
       FC_WALL_LID, FC_WALL_COUNT };

typedef struct fc_wall {
	int present;
	int axis;        /* 0, 1, 2: the wall's normal axis */
	int high;        /* 0: at lo along axis, 1: at hi */
	fc_vec3 n;       /* inward unit normal */
	double c;        /* inner face: n . x = c */
	double thickness;
	int ua, va;      /* the axes of u and v */
	double ou, ov;   /* world coordinates of u = 0 and v = 0 */
	double u0, u1, v0, v1; /* extent of the wall on its face [m] */
	int nholes;
	fc_hole *holes;
} fc_wall;

typedef struct fc_package {
	char name[32];
	fc_vec3 lo, hi;  /* outer box [m] */
	double board;    /* board thickness [m] */
	fc_wall wall[FC_WALL_COUNT];
} fc_package;

/** Names of the presets: "supervent", "open-box", "bin". */
FC_API const char *const *fc_package_presets(int *n);

/**
 * A preset package. `supervent`: outer 400 x 300 x 270 mm, 5 mm board, four
 * stadium slots on each end face (x- and x+), two near the floor and two
 * near the top (the vent geometry is an assumption, see docs/package.md);
 * `open-box`: the same box without vents; `bin`: 1.2 x 1.0 x 0.8 m, 20 mm
 * walls, no vents. All are open at the top (no lid).
 */
FC_API fc_status fc_package_create_preset(const char *name, fc_package **out);
/** The package of a case file's [package] section (preset + overrides). */
FC_API fc_status fc_package_from_params(const fc_params *p, fc_package **out);
/** Deep copy. */
FC_API fc_status fc_package_copy(const fc_package *p, fc_package **out);
FC_API void fc_package_destroy(fc_package **p);

/**
 * Resize the box (outer dimensions and board thickness, metres); existing
 * holes keep their (u, v) positions. FC_ERR_ARG for a box that leaves no
 * inner space.
 */
FC_API fc_status fc_package_set_box(fc_package *p, double lx, double ly,
                                    double lz, double board);
/** Close (or open) the top with a lid of the board thickness. */
FC_API void fc_package_set_lid(fc_package *p, int present);
/** Add a hole to wall `w`; checked by fc_package_check. */
FC_API fc_status fc_package_add_hole(fc_package *p, int w, const fc_hole *h);
/** Remove every hole of wall `w` (all walls when w < 0). */
FC_API void fc_package_clear_holes(fc_package *p, int w);
/**
 * Parse a hole line "WALL SHAPE U V W H [ANGLE_DEG]" (lengths in mm, as a
 * user measures them), WALL one of x- x+ y- y+ floor lid, SHAPE one of
 * rect circle slot.
 */
FC_API fc_status fc_hole_parse(const char *line, int *wall, fc_hole *h);

/**
 * Check the geometry: positive inner size, holes of positive size lying
 * wholly on their face and not overlapping each other. Errors name the wall
 * and the hole.
 */
FC_API fc_status fc_package_check(const fc_package *p);

/** Inner box (the space for fruit) [m]; the top is the lid's inner face, or
 * the top of the walls when open. */
FC_API void fc_package_inner(const fc_package *p, fc_vec3 *lo, fc_vec3 *hi);
/** Open area of wall `w`'s holes [m^2] and as a fraction of its outer face. */
FC_API double fc_package_open_area(const fc_package *p, int w,
                                   double *fraction);
/** Wall name: "x-", "x+", "y-", "y+", "floor", "lid". */
FC_API const char *fc_wall_name(int w);
/** Wall index from its name; -1 if unknown. */
FC_API int fc_wall_from_name(const char *name);

/** 2-D signed distance from (u, v) to the boundary of a hole (< 0 inside). */
FC_API double fc_hole_sdf(const fc_hole *h, double u, double v);
/** Area of a hole [m^2]. */
FC_API double fc_hole_area(const fc_hole *h);
/** Axis-aligned bounds of a hole on its face. */
FC_API void fc_hole_bounds(const fc_hole *h, double *u0, double *u1,
                           double *v0, double *v1);
/** Non-zero when (u, v) on wall w's face lies in one of its holes. */
FC_API int fc_wall_in_hole(const fc_wall *w, double u, double v);

/** Local coordinates of a point on wall w: u, v on the face and the depth
 * d = c - n . x behind the inner face (d in [0, t] inside the board). */
FC_API void fc_wall_local(const fc_wall *w, fc_vec3 x, double *u, double *v,
                          double *d);

/**
 * Exact signed distance from x to the board material of wall w (negative
 * inside the board) and, if `grad` is not NULL, its gradient (the unit
 * direction away from the material).
 */
FC_API double fc_wall_sdf(const fc_wall *w, fc_vec3 x, fc_vec3 *grad);

/** Signed distance to the nearest board material of the package, and the
 * wall it belongs to (may be NULL). */
FC_API double fc_package_sdf(const fc_package *p, fc_vec3 x, fc_vec3 *grad,
                             int *wall);
/** Non-zero when x lies in board material. */
FC_API int fc_package_inside_solid(const fc_package *p, fc_vec3 x);

/**
 * Points along the rims of wall w's holes, on both faces of the board, at
 * most `spacing` apart: the sharp edges a fruit can touch. *pts is
 * allocated (caller frees with fc_free); *n is the count.
 */
FC_API fc_status fc_wall_rim_points(const fc_wall *w, double spacing,
                                    fc_vec3 **pts, int *n);

#ifdef __cplusplus
}
#endif
#endif
