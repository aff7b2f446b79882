/**
# geom — vectors, quaternions, triangle meshes and their mass properties

- `fc_vec3`, `fc_quat`, `fc_mat3`: small value types with inline operations.
  A quaternion `q = (w, x, y, z)` of unit length rotates body coordinates to
  world coordinates: \f$ x_w = R(q)\,x_b \f$.
- `fc_mesh`: an indexed triangle mesh (shared vertices), counter-clockwise
  triangles seen from outside, so that normals point out.
- I/O: STL (binary and ASCII) read and write, OBJ and PLY (binary) write.
  An STL file is a triangle soup; the reader welds vertices that coincide
  exactly, so that topology can be checked. Malformed files are rejected with
  the file name, the line (ASCII) or triangle index (binary), and the reason.
- Checks: closed (every edge has two triangles), manifold (no edge with more
  than two triangles and one fan around every vertex), consistently oriented
  (every edge is used once in each direction) and outward (positive volume).
- Exact mass properties of a closed polyhedron by the divergence theorem,
  summing signed tetrahedra from the origin @cite{tonon2005}: volume, area,
  centroid, and the inertia tensor about the centroid for unit density.
- `fc_bvh`: a bounding-volume hierarchy over the triangles for ray casting
  (all hits along a ray) and closest-point queries.

Units are whatever the mesh is in; fruitcool uses metres inside.
*/
#ifndef FRUITCOOL_GEOM_H
#define FRUITCOOL_GEOM_H

#include <math.h>
#include <stdint.h>

#include "fruitcool/core.h"

#ifdef __cplusplus
extern "C" {
#endif

/* ------------------------------------------------------------------ vectors */

typedef struct fc_vec3 {
	double x, y, z;
} fc_vec3;

/** Unit quaternion w + xi + yj + zk. */
typedef struct fc_quat {
	double w, x, y, z;
} fc_quat;

/** 3x3 matrix, row-major: m[row][col]. */
typedef struct fc_mat3 {
	double m[3][3];
} fc_mat3;

static inline fc_vec3 fc_v3(double x, double y, double z)
{
	fc_vec3 r = {x, y, z};
	return r;
}
static inline fc_vec3 fc_v3_add(fc_vec3 a, fc_vec3 b)
{
	return fc_v3(a.x + b.x, a.y + b.y, a.z + b.z);
}
static inline fc_vec3 fc_v3_sub(fc_vec3 a, fc_vec3 b)
{
	return fc_v3(a.x - b.x, a.y - b.y, a.z - b.z);
}
static inline fc_vec3 fc_v3_scale(fc_vec3 a, double s)
{
	return fc_v3(a.x * s, a.y * s, a.z * s);
}
/** a + s b */
static inline fc_vec3 fc_v3_axpy(fc_vec3 a, double s, fc_vec3 b)
{
	return fc_v3(a.x + s * b.x, a.y + s * b.y, a.z + s * b.z);
}
static inline double fc_v3_dot(fc_vec3 a, fc_vec3 b)
{
	return a.x * b.x + a.y * b.y + a.z * b.z;
}
static inline fc_vec3 fc_v3_cross(fc_vec3 a, fc_vec3 b)
{
	return fc_v3(a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z,
	             a.x * b.y - a.y * b.x);
}
static inline double fc_v3_norm2(fc_vec3 a) { return fc_v3_dot(a, a); }
static inline double fc_v3_norm(fc_vec3 a) { return sqrt(fc_v3_dot(a, a)); }
/** a / |a|; the zero vector stays zero. */
static inline fc_vec3 fc_v3_normalize(fc_vec3 a)
{
	double n = fc_v3_norm(a);
	return n > 0 ? fc_v3_scale(a, 1.0 / n) : a;
}
static inline double fc_v3_get(fc_vec3 a, int i)
{
	return i == 0 ? a.x : (i == 1 ? a.y : a.z);
}
static inline void fc_v3_set(fc_vec3 *a, int i, double v)
{
	if (i == 0)
		a->x = v;
	else if (i == 1)
		a->y = v;
	else
		a->z = v;
}

/* ------------------------------------------------------------------ matrices */

static inline fc_mat3 fc_m3_identity(void)
{
	fc_mat3 r = {{{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}};
	return r;
}
static inline fc_vec3 fc_m3_mul_v(const fc_mat3 *a, fc_vec3 v)
{
	return fc_v3(a->m[0][0] * v.x + a->m[0][1] * v.y + a->m[0][2] * v.z,
	             a->m[1][0] * v.x + a->m[1][1] * v.y + a->m[1][2] * v.z,
	             a->m[2][0] * v.x + a->m[2][1] * v.y + a->m[2][2] * v.z);
}
/** a^T v */
static inline fc_vec3 fc_m3_tmul_v(const fc_mat3 *a, fc_vec3 v)
{
	return fc_v3(a->m[0][0] * v.x + a->m[1][0] * v.y + a->m[2][0] * v.z,
	             a->m[0][1] * v.x + a->m[1][1] * v.y + a->m[2][1] * v.z,
	             a->m[0][2] * v.x + a->m[1][2] * v.y + a->m[2][2] * v.z);
}
FC_API fc_mat3 fc_m3_mul(const fc_mat3 *a, const fc_mat3 *b);
FC_API fc_mat3 fc_m3_transpose(const fc_mat3 *a);
FC_API double fc_m3_det(const fc_mat3 *a);

/**
 * Eigen-decomposition of a symmetric 3x3 matrix by cyclic Jacobi rotations.
 * `eval` gets the eigenvalues in ascending order and the columns of `evec`
 * the matching unit eigenvectors, forming a right-handed basis (det = +1).
 */
FC_API void fc_m3_sym_eigen(const fc_mat3 *a, double eval[3], fc_mat3 *evec);

/* ------------------------------------------------------------------ quaternions */

static inline fc_quat fc_quat_identity(void)
{
	fc_quat q = {1, 0, 0, 0};
	return q;
}
/** Hamilton product a b (rotate by b, then by a). */
static inline fc_quat fc_quat_mul(fc_quat a, fc_quat b)
{
	fc_quat r = {a.w * b.w - a.x * b.x - a.y * b.y - a.z * b.z,
	             a.w * b.x + a.x * b.w + a.y * b.z - a.z * b.y,
	             a.w * b.y - a.x * b.z + a.y * b.w + a.z * b.x,
	             a.w * b.z + a.x * b.y - a.y * b.x + a.z * b.w};
	return r;
}
static inline fc_quat fc_quat_conj(fc_quat q)
{
	fc_quat r = {q.w, -q.x, -q.y, -q.z};
	return r;
}
FC_API fc_quat fc_quat_normalize(fc_quat q);
/** Rotation by `angle` [rad] about unit `axis`. */
FC_API fc_quat fc_quat_from_axis_angle(fc_vec3 axis, double angle);
/** The rotation of a rotation vector w (axis w/|w|, angle |w|). */
FC_API fc_quat fc_quat_exp(fc_vec3 w);
/** Rotate v by q: R(q) v. */
FC_API fc_vec3 fc_quat_rotate(fc_quat q, fc_vec3 v);
/** Rotate v by the inverse of q: R(q)^T v. */
FC_API fc_vec3 fc_quat_rotate_inv(fc_quat q, fc_vec3 v);
/** Rotation matrix of q. */
FC_API fc_mat3 fc_quat_to_mat3(fc_quat q);
/** Quaternion of a proper rotation matrix (det +1). */
FC_API fc_quat fc_quat_from_mat3(const fc_mat3 *r);
/** A uniformly random rotation from three uniform deviates in [0,1). */
FC_API fc_quat fc_quat_random(double u1, double u2, double u3);

/* ------------------------------------------------------------------ meshes */

/** Indexed triangle mesh. Owns its arrays. */
typedef struct fc_mesh {
	int nv;      /* vertices */
	int nt;      /* triangles */
	fc_vec3 *v;  /* nv vertex positions */
	int32_t *t;  /* 3*nt vertex indices, counter-clockwise from outside */
	int cap_v, cap_t;
} fc_mesh;

/** Create an empty mesh with room for `nv` vertices and `nt` triangles. */
FC_API fc_status fc_mesh_create(int nv, int nt, fc_mesh **out);
/** Free the mesh and set *m to NULL; NULL is allowed. */
FC_API void fc_mesh_destroy(fc_mesh **m);
/** Deep copy. The caller owns *out. */
FC_API fc_status fc_mesh_copy(const fc_mesh *m, fc_mesh **out);
/** Append a vertex; its index is returned through `idx` (may be NULL). */
FC_API fc_status fc_mesh_add_vertex(fc_mesh *m, fc_vec3 p, int *idx);
/** Append a triangle (a, b, c). */
FC_API fc_status fc_mesh_add_triangle(fc_mesh *m, int a, int b, int c);
/** Append all of `src`, its vertices transformed by x -> R(q) x + t. */
FC_API fc_status fc_mesh_append(fc_mesh *m, const fc_mesh *src, fc_quat q,
                                fc_vec3 t);
/** Transform all vertices: x -> R(q) (s x) + t. */
FC_API void fc_mesh_transform(fc_mesh *m, double s, fc_quat q, fc_vec3 t);
/** Axis-aligned bounding box. */
FC_API void fc_mesh_bounds(const fc_mesh *m, fc_vec3 *lo, fc_vec3 *hi);
/** Outward unit normal of triangle i (zero for a degenerate one). */
FC_API fc_vec3 fc_mesh_tri_normal(const fc_mesh *m, int i);
/** Area of triangle i. */
FC_API double fc_mesh_tri_area(const fc_mesh *m, int i);

/* ------------------------------------------------------------------ I/O */

/**
 * Read an STL file, binary or ASCII (detected from the content). Vertices at
 * identical positions are merged. Errors name the file and the line or
 * triangle: empty file, truncated file, a triangle count that disagrees with
 * the size, non-finite coordinates, malformed ASCII, more than `max_tri`
 * triangles (0: the default limit of 50 million).
 */
FC_API fc_status fc_stl_read(const char *path, int max_tri, fc_mesh **out);
/** The same from a buffer in memory; `name` is used in messages. */
FC_API fc_status fc_stl_read_buffer(const void *data, size_t len,
                                    const char *name, int max_tri,
                                    fc_mesh **out);
/** Write binary STL (through a temporary file and rename). */
FC_API fc_status fc_stl_write(const fc_mesh *m, const char *path,
                              const char *header);
/** Write ASCII STL. */
FC_API fc_status fc_stl_write_ascii(const fc_mesh *m, const char *path,
                                    const char *name);
/** Write Wavefront OBJ. */
FC_API fc_status fc_obj_write(const fc_mesh *m, const char *path);
/** Write binary little-endian PLY. */
FC_API fc_status fc_ply_write(const fc_mesh *m, const char *path);

/** A named per-triangle or per-vertex array for VTK output. */
typedef struct fc_vtk_array {
	const char *name;
	int ncomp;          /* 1 (scalar) or 3 (vector) */
	const double *data; /* ncomp values per triangle (or vertex) */
} fc_vtk_array;

/**
 * Write a mesh as a VTK XML PolyData file (.vtp, ASCII) for ParaView, with
 * optional cell (per-triangle) and point (per-vertex) arrays.
 */
FC_API fc_status fc_vtp_write(const fc_mesh *m, const char *path,
                              const fc_vtk_array *cell, int ncell,
                              const fc_vtk_array *point, int npoint);

/* ------------------------------------------------------------------ checks */

typedef struct fc_mesh_topology {
	int closed;          /* every edge is shared by exactly two triangles */
	int manifold;        /* no edge in > 2 triangles, one fan per vertex */
	int oriented;        /* every interior edge used once in each direction */
	int outward;         /* closed, oriented and signed volume > 0 */
	int boundary_edges;  /* edges with one triangle */
	int nonmanifold_edges; /* edges with more than two */
	int misoriented_edges; /* edges used twice in the same direction */
	int nonmanifold_vertices;
	int degenerate_triangles; /* zero area or repeated vertex */
	int unused_vertices;
	int components;      /* connected components (by shared edges) */
	int euler;           /* V - E + F */
} fc_mesh_topology;

/** Analyse the topology. */
FC_API fc_status fc_mesh_check(const fc_mesh *m, fc_mesh_topology *top);

/**
 * FC_OK when the mesh is closed, manifold and outward oriented; otherwise
 * FC_ERR_ARG with a message saying which and how many edges; `name`
 * prefixes the message.
 */
FC_API fc_status fc_mesh_require_closed(const fc_mesh *m, const char *name);

/** Merge vertices closer than `tol` and drop unused ones. */
FC_API fc_status fc_mesh_weld(fc_mesh *m, double tol);

/* ------------------------------------------------------------------ mass properties */

typedef struct fc_mass_props {
	double volume;     /* signed; positive for an outward closed mesh */
	double area;
	fc_vec3 centroid;  /* of the enclosed volume */
	fc_mat3 inertia;   /* about the centroid, for unit density */
} fc_mass_props;

/** Exact mass properties of a closed mesh (FC_ERR_ARG if volume is 0). */
FC_API fc_status fc_mesh_mass_props(const fc_mesh *m, fc_mass_props *mp);
/** Surface area only (any mesh). */
FC_API double fc_mesh_area(const fc_mesh *m);

/* ------------------------------------------------------------------ BVH */

typedef struct fc_bvh fc_bvh;

/** Build a BVH over the triangles of `m`, which must outlive it. */
FC_API fc_status fc_bvh_create(const fc_mesh *m, fc_bvh **out);
FC_API void fc_bvh_destroy(fc_bvh **b);

/** A ray hit: distance along the (unit) ray, triangle, and facing. */
typedef struct fc_ray_hit {
	double t;
	int tri;
	int entering; /* the ray enters the solid (dot(dir, normal) < 0) */
} fc_ray_hit;

/**
 * All intersections of the ray o + t d (d unit, t > tmin) with the mesh,
 * sorted by t. Writes up to `max` hits and returns the total number found
 * through `nhit` (which may exceed max). Hits on shared edges or vertices
 * are reported once (hits closer than 1e-12 of the ray length merge).
 * Thread-safe.
 */
FC_API void fc_bvh_ray_all(const fc_bvh *b, fc_vec3 o, fc_vec3 d, double tmin,
                           fc_ray_hit *hits, int max, int *nhit);

/** Closest point of the mesh to p; returns the distance and the triangle. */
FC_API double fc_bvh_closest(const fc_bvh *b, fc_vec3 p, fc_vec3 *closest,
                             int *tri);

#ifdef __cplusplus
}
#endif
#endif
