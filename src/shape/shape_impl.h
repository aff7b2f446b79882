/* Private declarations of the shape module. */
#ifndef FC_SHAPE_IMPL_H
#define FC_SHAPE_IMPL_H

#include "fruitcool/shape.h"

#define FC_SQRT2 1.41421356237309504880
#define FC_SH_MAX_DEGREE 40
#define FC_QUAD_MAX 256

/* n-point Gauss-Legendre nodes and weights on [-1, 1]. */
void fc_gauss_legendre(int n, double *x, double *w);

/* \oint f dOmega with nt Gauss-Legendre nodes in cos(theta) and np equal
 * steps in phi: exact for band-limited f of degree < min(2 nt, np). */
double fc_sphere_quadrature(int nt, int np, double (*f)(void *, fc_vec3),
                            void *user);

/* Mesh a radial function over the unit icosphere `sphere`: vertex i goes to
 * fn(u_i) u_i. FC_ERR_ARG if fn <= 0 or is not finite anywhere. */
fc_status fc_mesh_radial(const fc_mesh *sphere, fc_radial_fn fn, void *user,
                         fc_mesh **out);

/* Radius of an SH shape, as an fc_radial_fn (user is the fc_shape). */
double fc_shape_radius_fn(void *user, fc_vec3 u);

/* Third moment \int_V x_i^3 dV of a closed mesh about `c` along axis `e`. */
double fc_mesh_third_moment(const fc_mesh *m, fc_vec3 c, fc_vec3 e);

/* Largest caliper width perpendicular to z and the z extent of vertices. */
void fc_mesh_calipers(const fc_mesh *m, double *height, double *width);

#endif
