/*
 * Bounding-volume hierarchy over the triangles of a mesh.
 *
 * Build. Top-down, with a binned surface-area heuristic (16 bins along the
 * widest axis of the centroids, Wald 2007) choosing the split; leaves hold at most 4 triangles.
 * Below depth 40 the split becomes a median split, which halves the count,
 * so the depth stays under 40 + 31 and the traversal stacks are fixed
 * arrays. Nodes live in one flat array; the children of node i are
 * adjacent, at node[i].first and node[i].first + 1. Boxes are padded by a
 * hair (1e-10 of the mesh's size) so that round-off in the slab test never
 * loses a triangle that touches a box face.
 *
 * Rays. The ray-triangle test is the watertight one of Woop, Benthin and
 * Wald (2013) rather than Moller-Trumbore: the ray is sheared onto the z
 * axis, and the three 2-D edge functions of a shared edge are computed from
 * the same two sheared vertices in both triangles, so they come out exactly
 * opposite. A ray through a shared edge or vertex can therefore not slip
 * between the triangles; it hits all of them (edge functions of 0 count as
 * inside). Hits are then sorted by t and those within 1e-12 of the length
 * scale (the mesh's diagonal plus the ray origin's distance from it) are
 * grouped. A group is reported once, as entering or leaving by the sign of
 * (#entering - #leaving); a group where these balance is a ray grazing the
 * surface (a silhouette edge) and is dropped, so that counting crossings
 * still gives inside/outside.
 *
 * Closest point. Branch and bound: nearer child first, boxes farther than
 * the best distance so far pruned, the exact closest point on a triangle
 * by the Voronoi regions of Ericson (2005, section 5.1.5).
 *
 * Queries read the tree and the mesh only: any number of threads may query
 * one BVH at once.
 */
#include "geom/geom_impl.h"

#include <assert.h>
#include <stdlib.h>
#include <string.h>

#define LEAF_MAX 4
#define NBIN 16
#define SAH_DEPTH 40
#define STACK_MAX 192

typedef struct bvh_node {
	double lo[3], hi[3];
	int32_t first; /* leaf: first entry in idx; inner: left child */
	int32_t count; /* leaf: triangles (> 0); inner: 0 */
} bvh_node;

struct fc_bvh {
	const fc_mesh *m;
	bvh_node *node;
	int nnode;
	int32_t *idx;   /* triangle indices, leaves' ranges */
	fc_vec3 centre; /* of the mesh's box */
	double diag;    /* of the mesh's box */
};

/* ---------------------------------------------------------------- build */

typedef struct build_ctx {
	const double *box;  /* 6 per triangle: lo, hi */
	const double *cent; /* 3 per triangle */
	int32_t *idx;
	bvh_node *node;
	int nnode;
	double pad;
} build_ctx;

static double box_area(const double lo[3], const double hi[3])
{
	double dx = hi[0] - lo[0], dy = hi[1] - lo[1], dz = hi[2] - lo[2];
	if (!(dx >= 0) || !(dy >= 0) || !(dz >= 0))
		return 0;
	return dx * dy + dy * dz + dz * dx;
}

static void box_empty(double lo[3], double hi[3])
{
	for (int a = 0; a < 3; a++) {
		lo[a] = HUGE_VAL;
		hi[a] = -HUGE_VAL;
	}
}

/* Plain comparisons, not fmin/fmax: the build has no NaN (create refuses
 * them) and these inline, where libm's calls do not. */
static inline double mn(double a, double b) { return a < b ? a : b; }
static inline double mx(double a, double b) { return a > b ? a : b; }

static void box_grow(double lo[3], double hi[3], const double *b)
{
	for (int a = 0; a < 3; a++) {
		lo[a] = mn(lo[a], b[a]);
		hi[a] = mx(hi[a], b[3 + a]);
	}
}

static int bin_of(double c, double cmin, double scale)
{
	double x = (c - cmin) * scale;
	if (!(x >= 0))
		return 0;
	return x >= NBIN - 1 ? NBIN - 1 : (int)x;
}

/* Reorder idx[b, e) so that idx[k] holds the k-th smallest centroid. */
static void select_nth(const double *cent, int axis, int32_t *idx, int b,
                       int e, int k)
{
	while (e - b > 1) {
		int mid = b + (e - b) / 2;
		double piv = cent[3 * (size_t)idx[mid] + (size_t)axis];
		int i = b, j = e - 1;
		while (i <= j) {
			while (cent[3 * (size_t)idx[i] + (size_t)axis] < piv)
				i++;
			while (cent[3 * (size_t)idx[j] + (size_t)axis] > piv)
				j--;
			if (i <= j) {
				int32_t t = idx[i];
				idx[i++] = idx[j];
				idx[j--] = t;
			}
		}
		if (k <= j)
			e = j + 1;
		else if (k >= i)
			b = i;
		else
			return;
	}
}

/* Split idx[b, e) into [b, mid) and [mid, e); returns mid. */
static int split_range(const build_ctx *c, int b, int e, int depth)
{
	double cmin[3], cmax[3];
	for (int a = 0; a < 3; a++) {
		cmin[a] = HUGE_VAL;
		cmax[a] = -HUGE_VAL;
	}
	for (int i = b; i < e; i++)
		for (int a = 0; a < 3; a++) {
			double x = c->cent[3 * (size_t)c->idx[i] + (size_t)a];
			cmin[a] = mn(cmin[a], x);
			cmax[a] = mx(cmax[a], x);
		}
	int wide = 0;
	for (int a = 1; a < 3; a++)
		if (cmax[a] - cmin[a] > cmax[wide] - cmin[wide])
			wide = a;
	int best_axis = -1, best_split = 0;
	double best_cost = HUGE_VAL;
	/* Bin along the widest centroid axis only: a third of the work of
	 * trying all three, and rays ran as fast on a 1e6-triangle sphere. */
	for (int a = wide; a == wide && depth < SAH_DEPTH; a++) {
		double ext = cmax[a] - cmin[a];
		if (!(ext > 0))
			continue;
		double scale = NBIN / ext;
		double blo[NBIN][3], bhi[NBIN][3];
		int cnt[NBIN] = {0};
		for (int k = 0; k < NBIN; k++)
			box_empty(blo[k], bhi[k]);
		for (int i = b; i < e; i++) {
			int32_t t = c->idx[i];
			int k = bin_of(c->cent[3 * (size_t)t + (size_t)a], cmin[a],
			               scale);
			cnt[k]++;
			box_grow(blo[k], bhi[k], c->box + 6 * (size_t)t);
		}
		/* Cost of each plane k (bins < k go left): sweep both ways. */
		double right_area[NBIN];
		int right_cnt[NBIN];
		double lo[3], hi[3];
		box_empty(lo, hi);
		int n = 0;
		for (int k = NBIN - 1; k > 0; k--) {
			double bb[6] = {blo[k][0], blo[k][1], blo[k][2],
			                bhi[k][0], bhi[k][1], bhi[k][2]};
			box_grow(lo, hi, bb);
			n += cnt[k];
			right_area[k] = box_area(lo, hi);
			right_cnt[k] = n;
		}
		box_empty(lo, hi);
		n = 0;
		for (int k = 1; k < NBIN; k++) {
			double bb[6] = {blo[k - 1][0], blo[k - 1][1], blo[k - 1][2],
			                bhi[k - 1][0], bhi[k - 1][1], bhi[k - 1][2]};
			box_grow(lo, hi, bb);
			n += cnt[k - 1];
			if (n == 0 || right_cnt[k] == 0)
				continue;
			double cost = box_area(lo, hi) * n +
			              right_area[k] * right_cnt[k];
			if (cost < best_cost) {
				best_cost = cost;
				best_axis = a;
				best_split = k;
			}
		}
	}
	if (best_axis >= 0) {
		double scale = NBIN / (cmax[best_axis] - cmin[best_axis]);
		int i = b, j = e - 1;
		while (i <= j) {
			int k = bin_of(c->cent[3 * (size_t)c->idx[i] +
			                       (size_t)best_axis],
			               cmin[best_axis], scale);
			if (k < best_split) {
				i++;
			} else {
				int32_t t = c->idx[i];
				c->idx[i] = c->idx[j];
				c->idx[j--] = t;
			}
		}
		if (i > b && i < e)
			return i;
	}
	/* Median on the widest centroid axis: always halves the range. */
	int mid = b + (e - b) / 2;
	select_nth(c->cent, wide, c->idx, b, e, mid);
	return mid;
}

static void build(build_ctx *c, int ntri)
{
	struct {
		int node, b, e, depth;
	} stack[STACK_MAX];
	int sp = 0;
	c->nnode = 1;
	stack[sp].node = 0;
	stack[sp].b = 0;
	stack[sp].e = ntri;
	stack[sp].depth = 0;
	sp++;
	while (sp > 0) {
		sp--;
		int ni = stack[sp].node, b = stack[sp].b, e = stack[sp].e;
		int depth = stack[sp].depth;
		bvh_node *n = &c->node[ni];
		box_empty(n->lo, n->hi);
		for (int i = b; i < e; i++)
			box_grow(n->lo, n->hi, c->box + 6 * (size_t)c->idx[i]);
		for (int a = 0; a < 3; a++) {
			n->lo[a] -= c->pad;
			n->hi[a] += c->pad;
		}
		if (e - b <= LEAF_MAX) {
			n->first = b;
			n->count = e - b;
			continue;
		}
		int mid = split_range(c, b, e, depth);
		int left = c->nnode;
		c->nnode += 2;
		n->first = left;
		n->count = 0;
		/* Depth-first: at most one pending sibling per level. */
		assert(sp + 2 <= STACK_MAX);
		stack[sp].node = left + 1;
		stack[sp].b = mid;
		stack[sp].e = e;
		stack[sp].depth = depth + 1;
		sp++;
		stack[sp].node = left;
		stack[sp].b = b;
		stack[sp].e = mid;
		stack[sp].depth = depth + 1;
		sp++;
	}
}

fc_status fc_bvh_create(const fc_mesh *m, fc_bvh **out)
{
	FC_CHECK(out, FC_ERR_ARG, "fc_bvh_create: out is NULL");
	*out = NULL;
	FC_TRY(fc_mesh_validate(m, "fc_bvh_create"));
	for (int i = 0; i < m->nv; i++)
		FC_CHECK(isfinite(m->v[i].x) && isfinite(m->v[i].y) &&
		                 isfinite(m->v[i].z),
		         FC_ERR_ARG, "fc_bvh_create: vertex %d is not finite", i);
	size_t nt = (size_t)m->nt;
	fc_bvh *bv = fc_calloc(1, sizeof *bv);
	double *box = fc_malloc(6 * nt, sizeof *box);
	double *cent = fc_malloc(3 * nt, sizeof *cent);
	fc_status st = FC_OK;
	FC_CHECK_GOTO(st, bv && box && cent, FC_ERR_NOMEM, fail,
	              "out of memory building a BVH over %zu triangles", nt);
	bv->m = m;
	bv->idx = fc_malloc(nt, sizeof *bv->idx);
	bv->node = fc_malloc(2 * nt + 1, sizeof *bv->node);
	FC_CHECK_GOTO(st, bv->idx && bv->node, FC_ERR_NOMEM, fail,
	              "out of memory building a BVH over %zu triangles", nt);

	fc_vec3 lo, hi;
	fc_mesh_bounds(m, &lo, &hi);
	bv->centre = fc_v3_scale(fc_v3_add(lo, hi), 0.5);
	bv->diag = fc_v3_norm(fc_v3_sub(hi, lo));
	double amax = fmax(fmax(fabs(lo.x), fabs(hi.x)),
	                   fmax(fmax(fabs(lo.y), fabs(hi.y)),
	                        fmax(fabs(lo.z), fabs(hi.z))));
	for (size_t i = 0; i < nt; i++) {
		const int32_t *t = m->t + 3 * i;
		double *bb = box + 6 * i;
		box_empty(bb, bb + 3);
		for (int k = 0; k < 3; k++) {
			fc_vec3 p = m->v[t[k]];
			double q[6] = {p.x, p.y, p.z, p.x, p.y, p.z};
			box_grow(bb, bb + 3, q);
		}
		for (int a = 0; a < 3; a++)
			cent[3 * i + (size_t)a] = 0.5 * (bb[a] + bb[3 + a]);
		bv->idx[i] = (int32_t)i;
	}
	if (nt > 0) {
		build_ctx c = {box, cent, bv->idx, bv->node, 0,
		               1e-10 * (amax + bv->diag) + 1e-300};
		build(&c, (int)nt);
		bv->nnode = c.nnode;
	}
	fc_free(box);
	fc_free(cent);
	*out = bv;
	return FC_OK;
fail:
	fc_free(box);
	fc_free(cent);
	fc_bvh_destroy(&bv);
	return st;
}

void fc_bvh_destroy(fc_bvh **b)
{
	if (!b || !*b)
		return;
	fc_free((*b)->node);
	fc_free((*b)->idx);
	fc_free(*b);
	*b = NULL;
}

/* ---------------------------------------------------------------- rays */

typedef struct ray {
	double o[3], d[3], inv[3];
	int kx, ky, kz;
	double sx, sy, sz;
} ray;

/* Entry parameter of the ray into a node's box, or +inf if it misses. */
static double ray_box(const ray *r, const bvh_node *n, double tmin)
{
	double t0 = tmin, t1 = HUGE_VAL;
	for (int a = 0; a < 3; a++) {
		if (!(fabs(r->d[a]) > 0)) {
			/* Parallel to the slab: inside it or never. */
			if (r->o[a] < n->lo[a] || r->o[a] > n->hi[a])
				return HUGE_VAL;
			continue;
		}
		double ta = (n->lo[a] - r->o[a]) * r->inv[a];
		double tb = (n->hi[a] - r->o[a]) * r->inv[a];
		t0 = mx(t0, mn(ta, tb));
		t1 = mn(t1, mx(ta, tb));
	}
	return t0 <= t1 ? t0 : HUGE_VAL;
}

/* Watertight test; returns 1 with t and the facing on a hit. */
static int ray_tri(const ray *r, fc_vec3 pa, fc_vec3 pb, fc_vec3 pc,
                   double *t, int *entering)
{
	const double *o = r->o;
	double a[3] = {pa.x - o[0], pa.y - o[1], pa.z - o[2]};
	double b[3] = {pb.x - o[0], pb.y - o[1], pb.z - o[2]};
	double c[3] = {pc.x - o[0], pc.y - o[1], pc.z - o[2]};
	int kx = r->kx, ky = r->ky, kz = r->kz;
	double ax = a[kx] - r->sx * a[kz], ay = a[ky] - r->sy * a[kz];
	double bx = b[kx] - r->sx * b[kz], by = b[ky] - r->sy * b[kz];
	double cx = c[kx] - r->sx * c[kz], cy = c[ky] - r->sy * c[kz];
	double u = cx * by - cy * bx;
	double v = ax * cy - ay * cx;
	double w = bx * ay - by * ax;
	if ((u < 0 || v < 0 || w < 0) && (u > 0 || v > 0 || w > 0))
		return 0;
	double det = u + v + w;
	/* Zero: the ray lies in the triangle's plane (or it is degenerate). */
	if (!(fabs(det) > 0))
		return 0;
	double tt = (u * r->sz * a[kz] + v * r->sz * b[kz] + w * r->sz * c[kz]) /
	            det;
	*t = tt;
	/* det = -(sheared normal).z, so det > 0 when dot(d, n) < 0. */
	*entering = det > 0;
	return 1;
}

typedef struct hit_list {
	fc_ray_hit *h;
	int n, cap;
	fc_ray_hit local[64];
	int failed;
} hit_list;

static void hits_push(hit_list *l, double t, int tri, int entering)
{
	if (l->n == l->cap) {
		/* ray_all cannot fail, so a failed growth drops the hit and
		 * is reported once as a warning. */
		int cap = 2 * l->cap;
		fc_ray_hit *nh = fc_malloc((size_t)cap, sizeof *nh);
		if (!nh) {
			l->failed = 1;
			return;
		}
		memcpy(nh, l->h, (size_t)l->n * sizeof *nh);
		if (l->h != l->local)
			fc_free(l->h);
		l->h = nh;
		l->cap = cap;
	}
	fc_ray_hit *e = &l->h[l->n++];
	e->t = t;
	e->tri = tri;
	e->entering = entering;
}

static int hit_cmp(const void *pa, const void *pb)
{
	const fc_ray_hit *a = pa, *b = pb;
	if (a->t < b->t)
		return -1;
	if (a->t > b->t)
		return 1;
	return (a->tri > b->tri) - (a->tri < b->tri);
}

void fc_bvh_ray_all(const fc_bvh *b, fc_vec3 o, fc_vec3 d, double tmin,
                    fc_ray_hit *hits, int max, int *nhit)
{
	*nhit = 0;
	double dn = fc_v3_norm(d);
	if (!b || b->nnode == 0 || !(dn > 0) || !isfinite(dn))
		return;
	ray r;
	r.o[0] = o.x;
	r.o[1] = o.y;
	r.o[2] = o.z;
	r.d[0] = d.x;
	r.d[1] = d.y;
	r.d[2] = d.z;
	for (int a = 0; a < 3; a++)
		r.inv[a] = 1.0 / r.d[a];
	/* Shear frame: z along the largest component of d, and x, y swapped
	 * when it is negative so that the frame keeps its handedness. */
	r.kz = 0;
	for (int a = 1; a < 3; a++)
		if (fabs(r.d[a]) > fabs(r.d[r.kz]))
			r.kz = a;
	r.kx = (r.kz + 1) % 3;
	r.ky = (r.kx + 1) % 3;
	if (r.d[r.kz] < 0) {
		int t = r.kx;
		r.kx = r.ky;
		r.ky = t;
	}
	r.sx = r.d[r.kx] / r.d[r.kz];
	r.sy = r.d[r.ky] / r.d[r.kz];
	r.sz = 1.0 / r.d[r.kz];

	hit_list l;
	l.h = l.local;
	l.n = 0;
	l.cap = (int)(sizeof l.local / sizeof l.local[0]);
	l.failed = 0;
	const fc_mesh *m = b->m;
	int stack[STACK_MAX], sp = 0;
	if (ray_box(&r, &b->node[0], tmin) < HUGE_VAL)
		stack[sp++] = 0;
	while (sp > 0) {
		const bvh_node *n = &b->node[stack[--sp]];
		if (n->count > 0) {
			for (int i = n->first; i < n->first + n->count; i++) {
				int tri = b->idx[i];
				const int32_t *t = m->t + 3 * (size_t)tri;
				double th;
				int ent;
				if (ray_tri(&r, m->v[t[0]], m->v[t[1]], m->v[t[2]],
				            &th, &ent) &&
				    th > tmin)
					hits_push(&l, th, tri, ent);
			}
			continue;
		}
		for (int c = 0; c < 2; c++)
			if (ray_box(&r, &b->node[n->first + c], tmin) < HUGE_VAL) {
				assert(sp < STACK_MAX);
				stack[sp++] = n->first + c;
			}
	}
	if (l.failed)
		FC_WARN("fc_bvh_ray_all: out of memory: some of the hits are "
		        "missing");
	qsort(l.h, (size_t)l.n, sizeof *l.h, hit_cmp);

	/* Merge the hits of one crossing (shared edges and vertices). */
	double eps = 1e-12 * (b->diag + fc_v3_norm(fc_v3_sub(o, b->centre))) / dn;
	int out = 0;
	for (int g0 = 0, g1; g0 < l.n; g0 = g1) {
		int net = l.h[g0].entering ? 1 : -1;
		for (g1 = g0 + 1; g1 < l.n && l.h[g1].t - l.h[g1 - 1].t <= eps;
		     g1++)
			net += l.h[g1].entering ? 1 : -1;
		if (net == 0)
			continue;
		int k = g0;
		while ((l.h[k].entering != 0) != (net > 0))
			k++;
		if (out < max && hits) {
			hits[out] = l.h[k];
			hits[out].t = l.h[g0].t;
		}
		out++;
	}
	*nhit = out;
	if (l.h != l.local)
		fc_free(l.h);
}

/* ---------------------------------------------------------------- closest point */

/* Closest point of segment [a, b] to p. */
static fc_vec3 seg_closest(fc_vec3 p, fc_vec3 a, fc_vec3 b)
{
	fc_vec3 ab = fc_v3_sub(b, a);
	double l2 = fc_v3_norm2(ab);
	if (!(l2 > 0))
		return a;
	double t = fc_v3_dot(fc_v3_sub(p, a), ab) / l2;
	t = fmin(fmax(t, 0), 1);
	return fc_v3_axpy(a, t, ab);
}

/* The closest point on the three edges. */
static fc_vec3 edges_closest(fc_vec3 p, fc_vec3 a, fc_vec3 b, fc_vec3 c)
{
	fc_vec3 q[3] = {seg_closest(p, a, b), seg_closest(p, b, c),
	                seg_closest(p, c, a)};
	int k = 0;
	for (int i = 1; i < 3; i++)
		if (fc_v3_norm2(fc_v3_sub(p, q[i])) < fc_v3_norm2(fc_v3_sub(p, q[k])))
			k = i;
	return q[k];
}

/* num / den clamped to [0, 1]; 0 when round-off leaves den at 0. */
static double frac(double num, double den)
{
	return den > 0 ? fmin(fmax(num / den, 0), 1) : 0;
}

fc_vec3 fc_tri_closest_point(fc_vec3 p, fc_vec3 a, fc_vec3 b, fc_vec3 c)
{
	fc_vec3 ab = fc_v3_sub(b, a), ac = fc_v3_sub(c, a);
	/* A (nearly) flat triangle: the region tests below divide by its
	 * area and can pick a wrong region, so use its three edges. Below a
	 * sine of 1e-10 between the edges the two answers differ by less
	 * than 1e-10 of the triangle's size. */
	double n2 = fc_v3_norm2(fc_v3_cross(ab, ac));
	if (!(n2 > 1e-20 * fc_v3_norm2(ab) * fc_v3_norm2(ac)))
		return edges_closest(p, a, b, c);
	fc_vec3 ap = fc_v3_sub(p, a);
	double d1 = fc_v3_dot(ab, ap), d2 = fc_v3_dot(ac, ap);
	if (d1 <= 0 && d2 <= 0)
		return a; /* vertex region a */
	fc_vec3 bp = fc_v3_sub(p, b);
	double d3 = fc_v3_dot(ab, bp), d4 = fc_v3_dot(ac, bp);
	if (d3 >= 0 && d4 <= d3)
		return b;
	double vc = d1 * d4 - d3 * d2;
	if (vc <= 0 && d1 >= 0 && d3 <= 0)
		return fc_v3_axpy(a, frac(d1, d1 - d3), ab); /* edge ab */
	fc_vec3 cp = fc_v3_sub(p, c);
	double d5 = fc_v3_dot(ab, cp), d6 = fc_v3_dot(ac, cp);
	if (d6 >= 0 && d5 <= d6)
		return c;
	double vb = d5 * d2 - d1 * d6;
	if (vb <= 0 && d2 >= 0 && d6 <= 0)
		return fc_v3_axpy(a, frac(d2, d2 - d6), ac); /* edge ac */
	double va = d3 * d6 - d5 * d4;
	if (va <= 0 && d4 - d3 >= 0 && d5 - d6 >= 0) /* edge bc */
		return fc_v3_axpy(b, frac(d4 - d3, (d4 - d3) + (d5 - d6)),
		                  fc_v3_sub(c, b));
	/* Inside the face: barycentric coordinates from the region values,
	 * va + vb + vc = |ab x ac|^2 > 0 here. */
	double den = va + vb + vc;
	if (!(den > 0))
		return edges_closest(p, a, b, c);
	double v = vb / den, w = vc / den;
	return fc_v3_add(a, fc_v3_add(fc_v3_scale(ab, v), fc_v3_scale(ac, w)));
}

/* Squared distance from p to a box (0 inside). */
static double box_dist2(const bvh_node *n, fc_vec3 p)
{
	double s = 0, q[3] = {p.x, p.y, p.z};
	for (int a = 0; a < 3; a++) {
		double d = mx(mx(n->lo[a] - q[a], q[a] - n->hi[a]), 0);
		s += d * d;
	}
	return s;
}

double fc_bvh_closest(const fc_bvh *b, fc_vec3 p, fc_vec3 *closest, int *tri)
{
	double best = HUGE_VAL;
	fc_vec3 bq = p;
	int bt = -1;
	if (b && b->nnode > 0) {
		const fc_mesh *m = b->m;
		struct {
			int node;
			double d2;
		} stack[STACK_MAX];
		int sp = 0;
		stack[sp].node = 0;
		stack[sp].d2 = box_dist2(&b->node[0], p);
		sp++;
		while (sp > 0) {
			sp--;
			if (stack[sp].d2 >= best)
				continue;
			const bvh_node *n = &b->node[stack[sp].node];
			if (n->count > 0) {
				for (int i = n->first; i < n->first + n->count;
				     i++) {
					int k = b->idx[i];
					const int32_t *t = m->t + 3 * (size_t)k;
					fc_vec3 q = fc_tri_closest_point(
						p, m->v[t[0]], m->v[t[1]],
						m->v[t[2]]);
					double d2 = fc_v3_norm2(fc_v3_sub(p, q));
					if (d2 < best) {
						best = d2;
						bq = q;
						bt = k;
					}
				}
				continue;
			}
			int c0 = n->first, c1 = n->first + 1;
			double e0 = box_dist2(&b->node[c0], p);
			double e1 = box_dist2(&b->node[c1], p);
			/* Push the farther child first: the nearer one is
			 * searched first and tightens the bound. */
			if (e0 < e1) {
				int ti = c0;
				c0 = c1;
				c1 = ti;
				double td = e0;
				e0 = e1;
				e1 = td;
			}
			assert(sp + 2 <= STACK_MAX);
			if (e0 < best) {
				stack[sp].node = c0;
				stack[sp].d2 = e0;
				sp++;
			}
			if (e1 < best) {
				stack[sp].node = c1;
				stack[sp].d2 = e1;
				sp++;
			}
		}
	}
	if (closest)
		*closest = bq;
	if (tri)
		*tri = bt;
	return bt >= 0 ? sqrt(best) : HUGE_VAL;
}
