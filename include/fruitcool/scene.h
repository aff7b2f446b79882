/**
# scene — what the CFD sees: a package and the bodies placed in it

A scene is a package (walls with holes, `package.h`) and a list of bodies:
fruit shapes of a database placed by a rotation and a translation, or
spheres. It is written and read as one text file, `scene.fcs`:

    fruitcool-scene 1
    package NAME
    box LO_X LO_Y LO_Z HI_X HI_Y HI_Z BOARD       # outer box and board [m]
    lid 0|1
    hole WALL SHAPE U V W H ANGLE                 # [m], [rad]; WALL x- .. lid
    shapes PATH                                   # the shape database, relative to the file
    bodies N
    body ID SHAPE KIND RADIUS CX CY CZ QW QX QY QZ # KIND mesh|sphere
    ...
    end

A mesh body's surface is the database mesh NNNN.stl of SHAPE (whose centroid
is at its origin) moved by x -> R(q) x + c; a sphere body has centre c and
radius RADIUS. The equivalent-sphere scene of a packing has the same centres.
*/
#ifndef FRUITCOOL_SCENE_H
#define FRUITCOOL_SCENE_H

#include "fruitcool/core.h"
#include "fruitcool/geom.h"
#include "fruitcool/package.h"
#include "fruitcool/shape.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum fc_body_kind { FC_BODY_MESH, FC_BODY_SPHERE } fc_body_kind;

typedef struct fc_scene_body {
	int id;            /* 1-based */
	int shape;         /* 1-based database shape (mesh bodies) */
	fc_body_kind kind;
	double radius;     /* sphere radius [m] (mesh: volume-equivalent) */
	fc_vec3 c;         /* centroid [m] */
	fc_quat q;         /* orientation of the mesh */
} fc_scene_body;

typedef struct fc_scene {
	fc_package *pkg;
	char shapes[4096];     /* database folder as written ("" if none) */
	char dir[4096];        /* folder of the scene file (for relative paths) */
	int n;
	fc_scene_body *body;
	fc_shape_db *db;       /* loaded by fc_scene_load_shapes (owned) */
} fc_scene;

/** An empty scene in a package (copied). */
FC_API fc_status fc_scene_create(const fc_package *pkg, fc_scene **out);
FC_API void fc_scene_destroy(fc_scene **s);
FC_API fc_status fc_scene_add(fc_scene *s, const fc_scene_body *b);

/** Write the scene file (atomically). `shapes` is stored as given. */
FC_API fc_status fc_scene_write(const fc_scene *s, const char *path);
/** Read a scene file; errors name the file and line. */
FC_API fc_status fc_scene_read(const char *path, fc_scene **out);
/** Load the shape database the scene names (needed by mesh bodies). */
FC_API fc_status fc_scene_load_shapes(fc_scene *s);
/** The placed surface of body i (a new mesh the caller frees); spheres
 * are meshed as icospheres of subdivision `level`. */
FC_API fc_status fc_scene_body_mesh(const fc_scene *s, int i, int level,
                                    fc_mesh **out);
/** All bodies as one mesh. */
FC_API fc_status fc_scene_mesh(const fc_scene *s, int level, fc_mesh **out);

/** Overlaps of the sphere bodies of a scene (the equivalent-sphere scene
 * of a packing has some: its spheres are not the fruit). */
typedef struct fc_scene_overlaps {
	int pairs, walls;          /* overlapping sphere pairs, sphere-wall */
	double max_pair, max_wall; /* deepest overlaps [m] */
	double v_lens, v_caps;     /* overlap volumes [m^3] */
	double volume, area;       /* of all sphere bodies, overlaps counted
	                              once in volume */
} fc_scene_overlaps;

FC_API fc_status fc_scene_sphere_overlaps(const fc_scene *s,
                                          fc_scene_overlaps *o);

#ifdef __cplusplus
}
#endif
#endif
