/* Private declarations shared by the files of the geom module. */
#ifndef FC_GEOM_IMPL_H
#define FC_GEOM_IMPL_H

#include "fruitcool/geom.h"

/* The STL reader's triangle limit when the caller passes 0. */
#define FC_STL_MAX_TRI_DEFAULT 50000000

/*
 * Make room for `nv` vertices and `nt` triangles in total (not in addition),
 * so that the next appends cannot fail. FC_ERR_NOMEM leaves `m` unchanged.
 */
fc_status fc_mesh_reserve(fc_mesh *m, int nv, int nt);

/*
 * FC_ERR_ARG unless `m` is a usable mesh: counts not negative, arrays
 * present, every index in range. The struct is public, so a caller may
 * have filled it by hand; `who` names the caller in the message.
 */
fc_status fc_mesh_validate(const fc_mesh *m, const char *who);

/* Centre of the bounding box: the reference point of the volume sums. */
fc_vec3 fc_mesh_ref_point(const fc_mesh *m);

/*
 * Signed enclosed volume by the divergence theorem, tetrahedra from the
 * bounding-box centre (meaningful only for a closed mesh).
 */
double fc_mesh_signed_volume(const fc_mesh *m);

/* Closest point of triangle (a, b, c) to p (Ericson, §5.1.5). */
fc_vec3 fc_tri_closest_point(fc_vec3 p, fc_vec3 a, fc_vec3 b, fc_vec3 c);

#endif
