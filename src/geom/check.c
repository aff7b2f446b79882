/*
 * Topology of a triangle mesh.
 *
 * Every triangle gives three directed half-edges. Sorting them by their
 * undirected key (min, max vertex) with a radix sort brings the uses of one
 * edge together in O(n), so that a mesh of a million triangles is checked
 * in a fraction of a second:
 *
 * - one use: a boundary edge; more than two: a non-manifold edge;
 * - uses not split evenly between the two directions: a misoriented edge
 *   (for an ordinary edge, both triangles run it the same way);
 * - the triangles of an edge are joined in a union-find: components;
 * - the corners of the two triangles of a manifold edge, at each end of the
 *   edge, are joined in a second union-find over corners. Around a vertex
 *   the corners then fall into one class per fan; a vertex with more than
 *   one class (two cones touching at a tip) is non-manifold.
 *
 * Triangles with a repeated vertex index have no proper edges: they are
 * counted as degenerate and left out of the edge analysis. Triangles of
 * zero area with distinct indices are counted as degenerate but keep their
 * edges, since they still connect the surface.
 */
#include "geom/geom_impl.h"

#include <string.h>

typedef struct hedge {
	uint64_t key;  /* lo * nv + hi */
	uint32_t tri;
	uint8_t k;     /* the edge runs from corner k to corner k+1 */
	uint8_t fwd;   /* it runs from the lower index to the higher */
} hedge;

/* LSD radix sort on the key, 16 bits a pass; passes whose digit is the
 * same for every key (the high bits of small meshes) are skipped. */
static fc_status sort_hedges(hedge *h, size_t n)
{
	hedge *tmp = fc_malloc(n, sizeof *tmp);
	size_t *cnt = fc_malloc(65536, sizeof *cnt);
	if (!tmp || !cnt) {
		fc_free(tmp);
		fc_free(cnt);
		return FC_FAIL(FC_ERR_NOMEM, "out of memory sorting %zu edges",
		               n);
	}
	hedge *src = h, *dst = tmp;
	for (int shift = 0; shift < 64; shift += 16) {
		memset(cnt, 0, 65536 * sizeof *cnt);
		for (size_t i = 0; i < n; i++)
			cnt[(src[i].key >> shift) & 0xffff]++;
		if (n == 0 || cnt[(src[0].key >> shift) & 0xffff] == n)
			continue;
		size_t sum = 0;
		for (size_t d = 0; d < 65536; d++) {
			size_t c = cnt[d];
			cnt[d] = sum;
			sum += c;
		}
		for (size_t i = 0; i < n; i++)
			dst[cnt[(src[i].key >> shift) & 0xffff]++] = src[i];
		hedge *sw = src;
		src = dst;
		dst = sw;
	}
	if (src != h)
		memcpy(h, src, n * sizeof *h);
	fc_free(tmp);
	fc_free(cnt);
	return FC_OK;
}

static int32_t uf_find(int32_t *p, int32_t x)
{
	while (p[x] != x) {
		p[x] = p[p[x]]; /* path halving */
		x = p[x];
	}
	return x;
}

static void uf_union(int32_t *p, int32_t a, int32_t b)
{
	a = uf_find(p, a);
	b = uf_find(p, b);
	/* Link to the smaller root: deterministic and, with halving, fast. */
	if (a < b)
		p[b] = a;
	else if (b < a)
		p[a] = b;
}

static int repeated(const int32_t *t)
{
	return t[0] == t[1] || t[1] == t[2] || t[2] == t[0];
}

fc_status fc_mesh_check(const fc_mesh *m, fc_mesh_topology *top)
{
	FC_CHECK(top, FC_ERR_ARG, "fc_mesh_check: top is NULL");
	FC_TRY(fc_mesh_validate(m, "fc_mesh_check"));
	memset(top, 0, sizeof *top);
	size_t nt = (size_t)m->nt, nv = (size_t)m->nv;

	hedge *h = fc_malloc(3 * nt, sizeof *h);
	int32_t *tp = fc_malloc(nt, sizeof *tp);      /* triangles' union-find */
	int32_t *cp = fc_malloc(3 * nt, sizeof *cp);  /* corners' union-find */
	int32_t *first = fc_malloc(nv, sizeof *first); /* a corner class per vertex */
	unsigned char *flag = fc_calloc(nv, 1);       /* 1 used, 2 non-manifold */
	fc_status st = FC_OK;
	FC_CHECK_GOTO(st, h && tp && cp && first && flag, FC_ERR_NOMEM, done,
	              "out of memory checking a mesh of %zu triangles", nt);

	size_t nh = 0, nf = 0;
	for (size_t i = 0; i < nt; i++) {
		const int32_t *t = m->t + 3 * i;
		tp[i] = (int32_t)i;
		for (int k = 0; k < 3; k++) {
			cp[3 * i + (size_t)k] = (int32_t)(3 * i + (size_t)k);
			flag[t[k]] |= 1;
		}
		if (repeated(t) || !(fc_mesh_tri_area(m, (int)i) > 0))
			top->degenerate_triangles++;
		if (repeated(t))
			continue;
		nf++;
		for (int k = 0; k < 3; k++) {
			uint64_t a = (uint64_t)t[k], b = (uint64_t)t[(k + 1) % 3];
			hedge e;
			e.key = a < b ? a * nv + b : b * nv + a;
			e.tri = (uint32_t)i;
			e.k = (uint8_t)k;
			e.fwd = a < b;
			h[nh++] = e;
		}
	}
	FC_TRY_GOTO(st, sort_hedges(h, nh), done);

	size_t ne = 0;
	for (size_t g0 = 0, g1; g0 < nh; g0 = g1) {
		int nfwd = 0;
		for (g1 = g0; g1 < nh && h[g1].key == h[g0].key; g1++) {
			nfwd += h[g1].fwd;
			uf_union(tp, (int32_t)h[g0].tri, (int32_t)h[g1].tri);
		}
		size_t c = g1 - g0;
		ne++;
		if (c == 1)
			top->boundary_edges++;
		else if (c > 2)
			top->nonmanifold_edges++;
		if (c >= 2 && 2 * (size_t)nfwd != c)
			top->misoriented_edges++;
		if (c != 2)
			continue;
		/* Join the corners at each end of the edge across its two
		 * triangles: corner ka sits at the edge's start, kb at its end. */
		const hedge *e1 = &h[g0], *e2 = &h[g0 + 1];
		int32_t s1 = (int32_t)(3 * e1->tri + e1->k);
		int32_t t1 = (int32_t)(3 * e1->tri + (e1->k + 1u) % 3);
		int32_t s2 = (int32_t)(3 * e2->tri + e2->k);
		int32_t t2 = (int32_t)(3 * e2->tri + (e2->k + 1u) % 3);
		if (e1->fwd == e2->fwd) {
			uf_union(cp, s1, s2);
			uf_union(cp, t1, t2);
		} else {
			uf_union(cp, s1, t2);
			uf_union(cp, t1, s2);
		}
	}

	/* One corner class per vertex, or the vertex joins two fans. */
	size_t nvu = 0;
	for (size_t v = 0; v < nv; v++)
		first[v] = -1;
	for (size_t i = 0; i < nt; i++) {
		const int32_t *t = m->t + 3 * i;
		if (repeated(t))
			continue;
		for (int k = 0; k < 3; k++) {
			int32_t r = uf_find(cp, (int32_t)(3 * i + (size_t)k));
			int32_t v = t[k];
			if (first[v] < 0) {
				first[v] = r;
				nvu++;
			} else if (first[v] != r && !(flag[v] & 2)) {
				flag[v] |= 2;
				top->nonmanifold_vertices++;
			}
		}
	}
	for (size_t v = 0; v < nv; v++)
		if (!(flag[v] & 1))
			top->unused_vertices++;
	for (size_t i = 0; i < nt; i++)
		if (!repeated(m->t + 3 * i) && uf_find(tp, (int32_t)i) == (int32_t)i)
			top->components++;

	top->euler = (int)((long long)nvu - (long long)ne + (long long)nf);
	top->closed = top->boundary_edges == 0 && top->nonmanifold_edges == 0;
	top->manifold = top->nonmanifold_edges == 0 &&
	                top->nonmanifold_vertices == 0;
	top->oriented = top->misoriented_edges == 0;
	top->outward = top->closed && top->oriented && nf > 0 &&
	               fc_mesh_signed_volume(m) > 0;
done:
	fc_free(h);
	fc_free(tp);
	fc_free(cp);
	fc_free(first);
	fc_free(flag);
	return st;
}

fc_status fc_mesh_require_closed(const fc_mesh *m, const char *name)
{
	if (!name)
		name = "mesh";
	fc_mesh_topology top;
	FC_TRY(fc_mesh_check(m, &top));
	FC_CHECK(m->nt > 0, FC_ERR_ARG, "%s: mesh has no triangles", name);
	if (top.closed && top.manifold && top.outward)
		return FC_OK;
	/* Name every property that fails, with its count, in one message. */
	char msg[512];
	size_t n = 0;
	msg[0] = '\0';
#define FC_ADD_(...)                                                           \
	do {                                                                   \
		if (n < sizeof msg)                                            \
			n += (size_t)snprintf(msg + n, sizeof msg - n,         \
			                      __VA_ARGS__);                    \
	} while (0)
	if (top.boundary_edges)
		FC_ADD_("%smesh is not closed: %d boundary edges", n ? "; " : "",
		        top.boundary_edges);
	if (top.nonmanifold_edges)
		FC_ADD_("%smesh is not manifold: %d edges shared by more than "
		        "two triangles",
		        n ? "; " : "", top.nonmanifold_edges);
	if (top.nonmanifold_vertices)
		FC_ADD_("%smesh is not manifold: %d vertices joining separate "
		        "fans of triangles",
		        n ? "; " : "", top.nonmanifold_vertices);
	if (top.misoriented_edges)
		FC_ADD_("%smesh is not consistently oriented: %d misoriented "
		        "edges",
		        n ? "; " : "", top.misoriented_edges);
	if (!n && !top.outward)
		FC_ADD_("mesh is inside out: signed volume %g is not positive",
		        fc_mesh_signed_volume(m));
#undef FC_ADD_
	return FC_FAIL(FC_ERR_ARG, "%s: %s", name, msg);
}
