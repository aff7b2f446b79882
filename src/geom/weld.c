/*
 * Welding vertices within a distance.
 *
 * Vertices are bucketed in a uniform grid of cell size h >= tol held in a
 * hash table, so that a vertex's partners within tol lie in its own or the
 * 26 neighbouring cells: O(n) work for a mesh of roughly even spacing.
 * Vertices are visited in index order; each one joins the nearest earlier
 * representative within tol, or becomes a representative itself. This
 * greedy rule does not chain (a line of points 0.6 tol apart does not
 * collapse into one), which keeps the merge bounded by tol everywhere.
 */
#include "geom/geom_impl.h"

#include <string.h>

typedef struct cell_key {
	int64_t i, j, k;
} cell_key;

static uint64_t cell_hash(cell_key c)
{
	uint64_t h = (uint64_t)c.i * 0x9e3779b97f4a7c15ULL;
	h ^= (uint64_t)c.j * 0xc2b2ae3d27d4eb4fULL;
	h ^= (uint64_t)c.k * 0x165667b19e3779f9ULL;
	h ^= h >> 32;
	h *= 0xff51afd7ed558ccdULL;
	h ^= h >> 29;
	return h;
}

static int cell_eq(cell_key a, cell_key b)
{
	return a.i == b.i && a.j == b.j && a.k == b.k;
}

fc_status fc_mesh_weld(fc_mesh *m, double tol)
{
	FC_TRY(fc_mesh_validate(m, "fc_mesh_weld"));
	FC_CHECK(isfinite(tol) && tol >= 0, FC_ERR_ARG,
	         "fc_mesh_weld: tolerance %g is not a finite value >= 0", tol);
	size_t nv = (size_t)m->nv, nt = (size_t)m->nt;
	/* Cell indices of infinite coordinates would be undefined. */
	for (size_t v = 0; v < nv; v++)
		FC_CHECK(isfinite(m->v[v].x) && isfinite(m->v[v].y) &&
		                 isfinite(m->v[v].z),
		         FC_ERR_ARG, "fc_mesh_weld: vertex %zu is not finite", v);
	fc_vec3 lo, hi;
	fc_mesh_bounds(m, &lo, &hi);
	double ext = fmax(hi.x - lo.x, fmax(hi.y - lo.y, hi.z - lo.z));
	/* Cells may be larger than tol (the 27-cell search still finds every
	 * partner) but not so small that indices overflow: at most 1e15 a
	 * side, which is still the coordinates' own resolution, so a cell
	 * never holds more than a few distinct points. tol = 0 then merges
	 * exactly coincident vertices. */
	double h = fmax(tol, 1e-15 * ext);
	if (!(h > 0))
		h = 1;
	double tol2 = tol * tol;

	size_t cap = 64;
	while (cap < 2 * nv)
		cap *= 2;
	int32_t *slot = fc_malloc(cap, sizeof *slot);   /* first rep of a cell */
	int32_t *next = fc_malloc(nv, sizeof *next);    /* next rep in the cell */
	cell_key *ck = fc_malloc(nv, sizeof *ck);       /* cell of each vertex */
	int32_t *map = fc_malloc(nv, sizeof *map);      /* vertex -> rep */
	int32_t *newi = fc_malloc(nv, sizeof *newi);    /* rep -> new index */
	fc_vec3 *nvtx = fc_malloc(nv, sizeof *nvtx);
	int32_t *ntri = fc_malloc(3 * nt, sizeof *ntri);
	fc_status st = FC_OK;
	FC_CHECK_GOTO(st, slot && next && ck && map && newi && nvtx && ntri,
	              FC_ERR_NOMEM, fail,
	              "out of memory welding a mesh of %zu vertices", nv);
	memset(slot, 0xff, cap * sizeof *slot);

	for (size_t v = 0; v < nv; v++) {
		fc_vec3 p = m->v[v];
		cell_key c = {(int64_t)floor((p.x - lo.x) / h),
		              (int64_t)floor((p.y - lo.y) / h),
		              (int64_t)floor((p.z - lo.z) / h)};
		ck[v] = c;
		int32_t best = -1;
		double bd = 0;
		for (int dk = -1; dk <= 1; dk++)
			for (int dj = -1; dj <= 1; dj++)
				for (int di = -1; di <= 1; di++) {
					cell_key q = {c.i + di, c.j + dj, c.k + dk};
					size_t s = cell_hash(q) & (cap - 1);
					/* Find the cell's slot, then walk its reps. */
					while (slot[s] >= 0 && !cell_eq(ck[slot[s]], q))
						s = (s + 1) & (cap - 1);
					for (int32_t r = slot[s]; r >= 0; r = next[r]) {
						double d2 = fc_v3_norm2(
							fc_v3_sub(p, m->v[r]));
						if (d2 <= tol2 &&
						    (best < 0 || d2 < bd ||
						     (!(d2 > bd) && r < best))) {
							best = r;
							bd = d2;
						}
					}
				}
		if (best >= 0) {
			map[v] = best;
			continue;
		}
		map[v] = (int32_t)v;
		size_t s = cell_hash(c) & (cap - 1);
		while (slot[s] >= 0 && !cell_eq(ck[slot[s]], c))
			s = (s + 1) & (cap - 1);
		next[v] = slot[s];
		slot[s] = (int32_t)v;
	}

	/* Remap the triangles, dropping those the merge collapsed. */
	size_t kt = 0;
	for (size_t i = 0; i < nt; i++) {
		int32_t a = map[m->t[3 * i]], b = map[m->t[3 * i + 1]],
		        c = map[m->t[3 * i + 2]];
		if (a == b || b == c || c == a)
			continue;
		ntri[3 * kt] = a;
		ntri[3 * kt + 1] = b;
		ntri[3 * kt + 2] = c;
		kt++;
	}
	/* Keep only the vertices still referenced, in their old order. */
	for (size_t v = 0; v < nv; v++)
		newi[v] = -1;
	for (size_t i = 0; i < 3 * kt; i++)
		newi[ntri[i]] = 0;
	size_t kv = 0;
	for (size_t v = 0; v < nv; v++)
		if (newi[v] == 0) {
			nvtx[kv] = m->v[v];
			newi[v] = (int32_t)kv++;
		}
	for (size_t i = 0; i < 3 * kt; i++)
		ntri[i] = newi[ntri[i]];

	fc_free(m->v);
	fc_free(m->t);
	m->v = nvtx;
	m->t = ntri;
	m->cap_v = (int)nv;
	m->cap_t = (int)nt;
	m->nv = (int)kv;
	m->nt = (int)kt;
	nvtx = NULL;
	ntri = NULL;
fail:
	fc_free(slot);
	fc_free(next);
	fc_free(ck);
	fc_free(map);
	fc_free(newi);
	fc_free(nvtx);
	fc_free(ntri);
	return st;
}
