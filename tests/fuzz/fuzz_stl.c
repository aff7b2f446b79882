/*
 * Fuzz target for the STL reader: any bytes go in; the reader must reject
 * or accept them without crashing, reading out of bounds or leaking, and
 * whatever it accepts must survive the checks and the measures built on it.
 */
#include <stddef.h>
#include <stdint.h>

#include "fruitcool/geom.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	fc_mesh *m = NULL;
	/* A limit well above what 8 kB can hold, but far below the default:
	 * a forged count must be refused, not allocated. */
	if (fc_stl_read_buffer(data, size, "fuzz.stl", 1000000, &m) == FC_OK) {
		fc_mesh_topology top;
		fc_mass_props mp;
		(void)fc_mesh_check(m, &top);
		(void)fc_mesh_mass_props(m, &mp);
		(void)fc_mesh_area(m);
		/* The rest of what a reader's mesh feeds: a BVH and a weld. */
		fc_bvh *b = NULL;
		if (fc_bvh_create(m, &b) == FC_OK) {
			fc_ray_hit h[4];
			int n;
			fc_bvh_ray_all(b, fc_v3(0.1, 0.2, 0.3),
			               fc_v3_normalize(fc_v3(1, 0.5, 0.25)), 0, h,
			               4, &n);
			(void)fc_bvh_closest(b, fc_v3(0.5, -0.5, 2), NULL, NULL);
			fc_bvh_destroy(&b);
		}
		fc_mesh *w = NULL;
		if (fc_mesh_copy(m, &w) == FC_OK)
			(void)fc_mesh_weld(w, 1e-3);
		fc_mesh_destroy(&w);
	}
	fc_mesh_destroy(&m);
	fc_error_clear();
	return 0;
}
