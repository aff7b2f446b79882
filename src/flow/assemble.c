/* Assembly of transport equations on MAC control volumes: upwind in the
 * matrix, a bounded second-order deferred correction on the right-hand
 * side, central diffusion; boundary folds; under-relaxation and residuals. */
#include "flow/flow_impl.h"

#include <string.h>

/* Everything one face of a control volume contributes. The low face of
 * node P along axis a lies between L = P - st[a] and R = P; the high face
 * is the low face of P + st[a]. `q` is the flat index of the face's
 * right node and idx its node indices along x, y, z. The kernel below
 * computes the same quantities with the same arithmetic, hoisted. */
typedef struct face_val {
	double F;  /* mass flux towards +a [kg/s] */
	double D;  /* diffusive conductance [kg/s] */
	double aL, aR, dc;
} face_val;

static face_val face_eval(const fc_eqgeo *e, const double *phi,
                          const double *ua, const double *gam, double gconst,
                          fc_flow_scheme scheme, double rho, int a, long sa,
                          long q, const int idx[3])
{
	face_val r;
	int i = idx[0], j = idx[1], k = idx[2];
	double G1 = e->g1[a][0][i] * (e->g1[a][1][j] * e->g1[a][2][k]);
	double G2 = e->g2[a][0][i] * (e->g2[a][1][j] * e->g2[a][2][k]);
	double A = a == 0 ? e->W[1][j] * e->W[2][k] :
	           a == 1 ? e->W[0][i] * e->W[2][k] : e->W[0][i] * e->W[1][j];
	int ia = idx[a];
	r.F = rho * (G1 * ua[q - e->sc] + G2 * ua[q]);
	double gf = gconst;
	if (gam) {
		const long *o = e->gofs[a];
		gf = 0.25 * ((gam[q + o[0]] + gam[q + o[1]]) +
		             (gam[q + o[2]] + gam[q + o[3]]));
	}
	r.D = gf * A * e->idm[a][ia];
	fc_face(scheme, r.F, r.D, e->lp[a][ia], e->rp[a][ia], e->lm[a][ia],
	        e->rm[a][ia], phi[q - 2 * sa], phi[q - sa], phi[q], phi[q + sa],
	        &r.aL, &r.aR, &r.dc);
	return r;
}

/* The assembly kernel: every line (j, k) of the box, every node i. Table
 * values that depend on j and k only are hoisted; the arrays are
 * restrict-qualified so that the loop can be vectorised. */
/* The constants of one line (everything that depends on j and k). */
typedef struct line_k {
	double rho, gconst;
	long s1, s2, sc;
	int i0, i1;
	long go[3][4];
	double cx1, cx2, cy1l, cy2l, cy1h, cy2h, cz1l, cz2l, cz1h, cz2h, Ax, Wy, Wz, idyl, idyh, idzl, idzh, lpyl, rpyl, lmyl, rmyl, lpyh, rpyh, lmyh, rmyh, lpzl, rpzl, lmzl, rmzl, lpzh, rpzh, lmzh, rmzh, kA0, kA1;
	/* the relaxed deferred correction (NULL: none) and its factor:
	 * dcm <- dcm + beta (dc - dcm), and dcm enters b in place of dc */
	double *dcm;
	double beta;
} line_k;

/* The inner loop over i: restrict-qualified parameters (which GCC honours
 * after inlining, unlike restrict locals) let it vectorise. */
static inline __attribute__((always_inline)) void
line_kernel(const line_k *K, const fc_flow_scheme scheme, const int use_gam,
            const double *restrict phi, const double *restrict gam,
            const double *restrict u0, const double *restrict u1,
            const double *restrict u2, const double *restrict pp,
            double *restrict ap, double *restrict bb, double *restrict a0,
            double *restrict a1, double *restrict a2, double *restrict a3,
            double *restrict a4, double *restrict a5,
            const double *restrict gx1, const double *restrict gx2,
            const double *restrict gy1, const double *restrict gy2,
            const double *restrict gz1, const double *restrict gz2,
            const double *restrict W0, const double *restrict idx,
            const double *restrict lpx, const double *restrict rpx,
            const double *restrict lmx, const double *restrict rmx,
            double *restrict dcm)
{
	const double rho = K->rho, gconst = K->gconst;
	const long s1 = K->s1, s2 = K->s2, sc = K->sc;
	const int i0 = K->i0, i1 = K->i1;
	const double cx1 = K->cx1;
	const double cx2 = K->cx2;
	const double cy1l = K->cy1l;
	const double cy2l = K->cy2l;
	const double cy1h = K->cy1h;
	const double cy2h = K->cy2h;
	const double cz1l = K->cz1l;
	const double cz2l = K->cz2l;
	const double cz1h = K->cz1h;
	const double cz2h = K->cz2h;
	const double Ax = K->Ax;
	const double Wy = K->Wy;
	const double Wz = K->Wz;
	const double idyl = K->idyl;
	const double idyh = K->idyh;
	const double idzl = K->idzl;
	const double idzh = K->idzh;
	const double lpyl = K->lpyl;
	const double rpyl = K->rpyl;
	const double lmyl = K->lmyl;
	const double rmyl = K->rmyl;
	const double lpyh = K->lpyh;
	const double rpyh = K->rpyh;
	const double lmyh = K->lmyh;
	const double rmyh = K->rmyh;
	const double lpzl = K->lpzl;
	const double rpzl = K->rpzl;
	const double lmzl = K->lmzl;
	const double rmzl = K->rmzl;
	const double lpzh = K->lpzh;
	const double rpzh = K->rpzh;
	const double lmzh = K->lmzh;
	const double rmzh = K->rmzh;
	const double kA0 = K->kA0;
	const double kA1 = K->kA1;
	const double beta = K->beta;
	const long go[3][4] = {{K->go[0][0], K->go[0][1], K->go[0][2], K->go[0][3]},
	                        {K->go[1][0], K->go[1][1], K->go[1][2], K->go[1][3]},
	                        {K->go[2][0], K->go[2][1], K->go[2][2], K->go[2][3]}};
	for (int i = i0; i < i1; i++) {
		const double W0i = W0[i];
		const double Ay = W0i * Wz, Az = W0i * Wy;
		double gxl = gconst, gxh = gconst, gyl = gconst, gyh = gconst,
		       gzl = gconst, gzh = gconst;
		if (use_gam) {
			gxl = 0.25 * ((gam[i + go[0][0]] + gam[i + go[0][1]]) + (gam[i + go[0][2]] + gam[i + go[0][3]]));
			gxh = 0.25 * ((gam[i + 1 + go[0][0]] + gam[i + 1 + go[0][1]]) + (gam[i + 1 + go[0][2]] + gam[i + 1 + go[0][3]]));
			gyl = 0.25 * ((gam[i + go[1][0]] + gam[i + go[1][1]]) + (gam[i + go[1][2]] + gam[i + go[1][3]]));
			gyh = 0.25 * ((gam[i + s1 + go[1][0]] + gam[i + s1 + go[1][1]]) + (gam[i + s1 + go[1][2]] + gam[i + s1 + go[1][3]]));
			gzl = 0.25 * ((gam[i + go[2][0]] + gam[i + go[2][1]]) + (gam[i + go[2][2]] + gam[i + go[2][3]]));
			gzh = 0.25 * ((gam[i + s2 + go[2][0]] + gam[i + s2 + go[2][1]]) + (gam[i + s2 + go[2][2]] + gam[i + s2 + go[2][3]]));
		}
		double aL, aR, dc, apv = 0, bv = 0;
		/* x low face (node i) and high face (node i + 1) */
		double F = rho * ((gx1[i] * cx1) * u0[i - sc] + (gx2[i] * cx2) * u0[i]);
		fc_face(scheme, F, gxl * Ax * idx[i], lpx[i], rpx[i], lmx[i], rmx[i],
		        phi[i - 2], phi[i - 1], phi[i], phi[i + 1], &aL, &aR, &dc);
		a0[i] = aL;
		apv += aR;
		bv += dc;
		F = rho * ((gx1[i + 1] * cx1) * u0[i + 1 - sc] + (gx2[i + 1] * cx2) * u0[i + 1]);
		fc_face(scheme, F, gxh * Ax * idx[i + 1], lpx[i + 1], rpx[i + 1], lmx[i + 1], rmx[i + 1],
		        phi[i - 1], phi[i], phi[i + 1], phi[i + 2], &aL, &aR, &dc);
		a1[i] = aR;
		apv += aL;
		bv -= dc;
		/* y */
		F = rho * ((gy1[i] * cy1l) * u1[i - sc] + (gy2[i] * cy2l) * u1[i]);
		fc_face(scheme, F, gyl * Ay * idyl, lpyl, rpyl, lmyl, rmyl,
		        phi[i - 2 * s1], phi[i - s1], phi[i], phi[i + s1], &aL, &aR, &dc);
		a2[i] = aL;
		apv += aR;
		bv += dc;
		F = rho * ((gy1[i] * cy1h) * u1[i + s1 - sc] + (gy2[i] * cy2h) * u1[i + s1]);
		fc_face(scheme, F, gyh * Ay * idyh, lpyh, rpyh, lmyh, rmyh,
		        phi[i - s1], phi[i], phi[i + s1], phi[i + 2 * s1], &aL, &aR, &dc);
		a3[i] = aR;
		apv += aL;
		bv -= dc;
		/* z */
		F = rho * ((gz1[i] * cz1l) * u2[i - sc] + (gz2[i] * cz2l) * u2[i]);
		fc_face(scheme, F, gzl * Az * idzl, lpzl, rpzl, lmzl, rmzl,
		        phi[i - 2 * s2], phi[i - s2], phi[i], phi[i + s2], &aL, &aR, &dc);
		a4[i] = aL;
		apv += aR;
		bv += dc;
		F = rho * ((gz1[i] * cz1h) * u2[i + s2 - sc] + (gz2[i] * cz2h) * u2[i + s2]);
		fc_face(scheme, F, gzh * Az * idzh, lpzh, rpzh, lmzh, rmzh,
		        phi[i - s2], phi[i], phi[i + s2], phi[i + 2 * s2], &aL, &aR, &dc);
		a5[i] = aR;
		apv += aL;
		bv -= dc;
		if (dcm) {
			double d = dcm[i] + beta * (bv - dcm[i]);
			dcm[i] = d;
			bv = d;
		}
		bv += (pp[i - sc] - pp[i]) * (kA0 + W0i * kA1);
		ap[i] = apv;
		bb[i] = bv;
	}
}

static inline __attribute__((always_inline)) void
assemble_line(fc_flow *f, const fc_eqgeo *e, const double *phi_,
              const double *gam_, double gconst, const fc_flow_scheme scheme,
              const int use_gam, const int lo[3], const int hi[3], long L,
              const fc_lineseg *seg)
{
	const fc_grid *g = f->g;
	const long s1 = g->sx, s2 = (long)g->sx * g->sy;
	const double rho = f->o.rho;
	const int c = e->c;
	const long sc = e->sc;
	const int nj = hi[1] - lo[1];
	const int i0 = lo[0], i1 = hi[0];
	const long go[3][4] = {
		{e->gofs[0][0], e->gofs[0][1], e->gofs[0][2], e->gofs[0][3]},
		{e->gofs[1][0], e->gofs[1][1], e->gofs[1][2], e->gofs[1][3]},
		{e->gofs[2][0], e->gofs[2][1], e->gofs[2][2], e->gofs[2][3]}};
	{
		const int j = lo[1] + (int)(L % nj), k = lo[2] + (int)(L / nj);
		const long base = (((long)k + FC_NG) * g->sy + (j + FC_NG)) * g->sx + FC_NG;
		const double *phi = phi_ + base;
		const double *gam = use_gam ? gam_ + base : NULL;
		const double *u0 = f->u[0] + base;
		const double *u1 = f->u[1] + base;
		const double *u2 = f->u[2] + base;
		const double *pp = f->p + base;
		double *ap = f->ap + base, *bb = f->b + base;
		double *a0 = f->an[0] + base, *a1 = f->an[1] + base;
		double *a2 = f->an[2] + base, *a3 = f->an[3] + base;
		double *a4 = f->an[4] + base, *a5 = f->an[5] + base;
		/* x tables (vary with i) */
		const double *gx1 = e->g1[0][0], *gx2 = e->g2[0][0];
		const double *gy1 = e->g1[1][0], *gy2 = e->g2[1][0];
		const double *gz1 = e->g1[2][0], *gz2 = e->g2[2][0];
		const double *W0 = e->W[0], *idx = e->idm[0];
		const double *lpx = e->lp[0], *rpx = e->rp[0];
		const double *lmx = e->lm[0], *rmx = e->rm[0];
		/* j, k constants */
		const double Wy = e->W[1][j], Wz = e->W[2][k];
		const double cx1 = e->g1[0][1][j] * e->g1[0][2][k];
		const double cx2 = e->g2[0][1][j] * e->g2[0][2][k];
		const double cy1l = e->g1[1][1][j] * e->g1[1][2][k];
		const double cy2l = e->g2[1][1][j] * e->g2[1][2][k];
		const double cy1h = e->g1[1][1][j + 1] * e->g1[1][2][k];
		const double cy2h = e->g2[1][1][j + 1] * e->g2[1][2][k];
		const double cz1l = e->g1[2][1][j] * e->g1[2][2][k];
		const double cz2l = e->g2[2][1][j] * e->g2[2][2][k];
		const double cz1h = e->g1[2][1][j] * e->g1[2][2][k + 1];
		const double cz2h = e->g2[2][1][j] * e->g2[2][2][k + 1];
		const double Ax = Wy * Wz;
		const double idyl = e->idm[1][j], idyh = e->idm[1][j + 1];
		const double idzl = e->idm[2][k], idzh = e->idm[2][k + 1];
		const double lpyl = e->lp[1][j], rpyl = e->rp[1][j], lmyl = e->lm[1][j], rmyl = e->rm[1][j];
		const double lpyh = e->lp[1][j + 1], rpyh = e->rp[1][j + 1], lmyh = e->lm[1][j + 1], rmyh = e->rm[1][j + 1];
		const double lpzl = e->lp[2][k], rpzl = e->rp[2][k], lmzl = e->lm[2][k], rmzl = e->rm[2][k];
		const double lpzh = e->lp[2][k + 1], rpzh = e->rp[2][k + 1], lmzh = e->lm[2][k + 1], rmzh = e->rm[2][k + 1];
		/* the area normal to c, A = kA0 + W0[i] kA1 (0 for cells) */
		const double kA0 = c == 0 ? Ax : 0.0;
		const double kA1 = c == 1 ? Wz : c == 2 ? Wy : 0.0;
		line_k K;
		K.rho = rho;
		K.gconst = gconst;
		K.s1 = s1;
		K.s2 = s2;
		K.sc = sc;
		K.i0 = i0;
		K.i1 = i1;
		memcpy(K.go, go, sizeof K.go);
		K.cx1 = cx1;
		K.cx2 = cx2;
		K.cy1l = cy1l;
		K.cy2l = cy2l;
		K.cy1h = cy1h;
		K.cy2h = cy2h;
		K.cz1l = cz1l;
		K.cz2l = cz2l;
		K.cz1h = cz1h;
		K.cz2h = cz2h;
		K.Ax = Ax;
		K.Wy = Wy;
		K.Wz = Wz;
		K.idyl = idyl;
		K.idyh = idyh;
		K.idzl = idzl;
		K.idzh = idzh;
		K.lpyl = lpyl;
		K.rpyl = rpyl;
		K.lmyl = lmyl;
		K.rmyl = rmyl;
		K.lpyh = lpyh;
		K.rpyh = rpyh;
		K.lmyh = lmyh;
		K.rmyh = rmyh;
		K.lpzl = lpzl;
		K.rpzl = rpzl;
		K.lmzl = lmzl;
		K.rmzl = rmzl;
		K.lpzh = lpzh;
		K.rpzh = rpzh;
		K.lmzh = lmzh;
		K.rmzh = rmzh;
		K.kA0 = kA0;
		K.kA1 = kA1;
		K.dcm = c >= 0 && f->dcm[c] ? f->dcm[c] + base : NULL;
		K.beta = c >= 0 && f->dcm_live[c] ? f->o.dc_relax : 1.0;
		int whole[2];
		const int *run;
		const long nrun = fc_lineseg_line(seg, L, whole, i1 - i0, &run);
		for (long r = 0; r < nrun; r++) {
			K.i0 = i0 + run[2 * r];
			K.i1 = i0 + run[2 * r + 1];
			line_kernel(&K, scheme, use_gam, phi, gam, u0, u1, u2, pp, ap,
			            bb, a0, a1, a2, a3, a4, a5, gx1, gx2, gy1, gy2, gz1,
			            gz2, W0, idx, lpx, rpx, lmx, rmx, K.dcm);
		}
	}
}

/* One instantiation per scheme and viscosity kind, so that the limiter
 * and the diffusivity lookup are resolved at compile time. */
#define FC_ASM(name, scheme, gam_on)                                            \
	static void name(fc_flow *f, const fc_eqgeo *e, const double *phi,     \
	                 const double *gam, double gconst, const int lo[3],    \
	                 const int hi[3], const fc_lineseg *seg)               \
	{                                                                      \
		const long nlines = (long)(hi[1] - lo[1]) * (hi[2] - lo[2]);   \
		_Pragma("omp parallel for schedule(static) if (nlines * (hi[0] - lo[0]) > f->omp_min / 2)") \
		for (long L = 0; L < nlines; L++)                              \
			assemble_line(f, e, phi, gam, gconst, scheme, gam_on,  \
			              lo, hi, L, seg);                         \
	}
FC_ASM(asm_up_c, FC_SCHEME_UPWIND, 0)
FC_ASM(asm_up_v, FC_SCHEME_UPWIND, 1)
FC_ASM(asm_ce_c, FC_SCHEME_CENTRAL, 0)
FC_ASM(asm_ce_v, FC_SCHEME_CENTRAL, 1)
FC_ASM(asm_mm_c, FC_SCHEME_MINMOD, 0)
FC_ASM(asm_mm_v, FC_SCHEME_MINMOD, 1)
FC_ASM(asm_vl_c, FC_SCHEME_VANLEER, 0)
FC_ASM(asm_vl_v, FC_SCHEME_VANLEER, 1)
FC_ASM(asm_mc_c, FC_SCHEME_MUSCL, 0)
FC_ASM(asm_mc_v, FC_SCHEME_MUSCL, 1)
FC_ASM(asm_ll_c, FC_SCHEME_LIMITED_LINEAR, 0)
FC_ASM(asm_ll_v, FC_SCHEME_LIMITED_LINEAR, 1)
FC_ASM(asm_sm_c, FC_SCHEME_SMOOTH, 0)
FC_ASM(asm_sm_v, FC_SCHEME_SMOOTH, 1)
#undef FC_ASM

typedef void (*asm_fn)(fc_flow *, const fc_eqgeo *, const double *,
                       const double *, double, const int *, const int *,
                       const fc_lineseg *);

void fc_flow_assemble_transport(fc_flow *f, const fc_eqgeo *e,
                                const double *phi, const double *gamma,
                                double gconst, fc_flow_scheme scheme,
                                const int lo[3], const int hi[3],
                                const fc_lineseg *seg)
{
	static const asm_fn tab[][2] = {
		{asm_up_c, asm_up_v}, {asm_ce_c, asm_ce_v}, {asm_mm_c, asm_mm_v},
		{asm_vl_c, asm_vl_v}, {asm_mc_c, asm_mc_v}, {asm_ll_c, asm_ll_v},
		{asm_sm_c, asm_sm_v}};
	enum { ns = sizeof tab / sizeof tab[0] };
	_Static_assert(ns == (int)FC_SCHEME_LAST + 1,
	               "one assembly per convection scheme");
	int s = (int)scheme;
	if (s < 0 || s >= ns)
		s = (int)FC_SCHEME_LIMITED_LINEAR;
	tab[s][gamma != NULL](f, e, phi, gamma, gconst, lo, hi, seg);
}

/* ------------------------------------------------------------------ boundary folds */

/* Visit the unknowns of the box [lo, hi) next to side (a, s): calls
 * fn for each with the flat index and node indices. */
#define FOR_SIDE(g, a, s, lo, hi, P, id, ...)                                 \
	do {                                                                   \
		int lo_[3] = {(lo)[0], (lo)[1], (lo)[2]};                      \
		int hi_[3] = {(hi)[0], (hi)[1], (hi)[2]};                      \
		if ((s) == 0)                                                  \
			hi_[a] = lo_[a] + 1;                                   \
		else                                                           \
			lo_[a] = hi_[a] - 1;                                   \
		for (int k_ = lo_[2]; k_ < hi_[2]; k_++)                       \
			for (int j_ = lo_[1]; j_ < hi_[1]; j_++)               \
				for (int i_ = lo_[0]; i_ < hi_[0]; i_++) {     \
					long P = (long)FC_IDX_RAW(g, i_, j_, k_); \
					int id[3] = {i_, j_, k_};              \
					__VA_ARGS__                            \
				}                                              \
	} while (0)

void fc_flow_fold_momentum(fc_flow *f, int c, const int lo[3],
                           const int hi[3])
{
	const fc_grid *g = f->g;
	const fc_eqgeo *e = &f->geo[c];
	const long st[3] = {1, g->sx, (long)g->sx * g->sy};
	const double *phi = f->u[c];
	const double *gam = f->mu_uniform ? NULL : f->mu;
	for (int a = 0; a < 3; a++)
		for (int s = 0; s < 2; s++) {
			if (!g->phys[a][s])
				continue;
			const fc_flow_bc *bc = &f->o.bc[a][s];
			double *nb = f->an[2 * a + s];
			if (a == c) {
				/* normal component: only an outlet face is an
				 * unknown; its outer neighbour has zero gradient */
				if (bc->type != FC_BC_OUTLET)
					continue;
				FOR_SIDE(g, a, s, lo, hi, P, id, {
					(void)id;
					f->ap[P] -= nb[P];
					nb[P] = 0;
				});
				continue;
			}
			int dir = bc->type == FC_BC_INLET || bc->type == FC_BC_WALL;
			const fc_bcval *bv = &f->bcv[a][s];
			FOR_SIDE(g, a, s, lo, hi, P, id, {
				if (!dir) {
					f->ap[P] -= nb[P];
					nb[P] = 0;
				} else {
					int idf[3] = {id[0], id[1], id[2]};
					long q = P;
					if (s == 1) {
						idf[a]++;
						q += st[a];
					}
					face_val fv = face_eval(e, phi, f->u[a], gam,
					                        f->o.mu, f->o.scheme,
					                        f->o.rho, a, st[a], q,
					                        idf);
					double ub = fc_bcval_at(bv, c, id[bv->t0],
					                        id[bv->t1]);
					f->ap[P] += fv.D;
					nb[P] = 0;
					if (s == 0)
						f->b[P] += -fv.dc +
						           (2 * fv.D + fc_pos(fv.F)) * ub;
					else
						f->b[P] += fv.dc +
						           (2 * fv.D - fc_neg(fv.F)) * ub;
				}
			});
		}
}

/* ------------------------------------------------------------------ relaxation and residuals */

fc_status fc_flow_relax(fc_flow *f, int c, const double *x, double alpha,
                        int pseudo, double scale, const int lo[3],
                        const int hi[3], const fc_lineseg *seg, double *res)
{
	const fc_grid *g = f->g;
	const long s1 = g->sx, s2 = (long)g->sx * g->sy;
	const int nj = hi[1] - lo[1], nk = hi[2] - lo[2];
	const long nlines = (long)nj * nk;
	FC_TRY(fc_flow_partial(f, (size_t)nlines, 3));
	double *part = f->partial;
	/* the mean of x, for the normalisation */
#pragma omp parallel for schedule(static) if (nlines * (hi[0] - lo[0]) > f->omp_min)
	for (long L = 0; L < nlines; L++) {
		int j = lo[1] + (int)(L % nj), k = lo[2] + (int)(L / nj);
		const double *xr = x + FC_IDX_RAW(g, 0, j, k);
		double s = 0;
		for (int i = lo[0]; i < hi[0]; i++)
			s += xr[i];
		part[3 * L] = s;
		part[3 * L + 1] = (double)(hi[0] - lo[0]);
		part[3 * L + 2] = 0;
	}
	double m[3];
	fc_flow_partial_sum(f, (size_t)nlines, 3, m);
	const double xbar = m[1] > 0 ? m[0] / m[1] : 0.0;
	const double ia = 1.0 / alpha;
	const double floor_ = FC_RES_FLOOR * scale;
	const double pt = pseudo && f->o.cfl > 0 ? 1.0 / f->o.cfl : 0.0;
	const int simplec = f->o.simplec;
	double *ap = f->ap, *b = f->b;
	double *const *an = f->an;
	double *D = c >= 0 && c < 3 ? f->D[c] : NULL;
	const fc_eqgeo *e = c >= 0 && c < 3 ? &f->geo[c] : NULL;
	const int masked = D && (f->solid || f->fblock[c]);
	const long stc = c == 0 ? 1 : c == 1 ? s1 : s2;
	/* selective frequency damping: s a_P (ubar - u) on the momentum rows,
	 * left out of the residual (it vanishes at convergence, where the
	 * filtered velocity is the velocity) */
	const double *ubar = D && f->sfd[c] && f->sfd_live ? f->sfd[c] : NULL;
	const double sgain = f->o.sfd_gain;
#pragma omp parallel for schedule(static) if (nlines * (hi[0] - lo[0]) > f->omp_min)
	for (long L = 0; L < nlines; L++) {
		int j = lo[1] + (int)(L % nj), k = lo[2] + (int)(L / nj);
		double sr = 0, sn = 0;
		double Aj = 0;
		if (e)
			Aj = c == 0 ? e->W[1][j] * e->W[2][k] : 0;
		/* with seg: the rows between its runs are u = 0 identity rows
		 * (ap 1, no neighbours, b 0: the flow's masks, set before and
		 * left as they are): only their share of the norms is
		 * computed, with the same arithmetic as the general row below */
		long r = seg ? seg->off[L] : 0;
		const long rend = seg ? seg->off[L + 1] : 0;
		for (int i = lo[0]; i < hi[0]; i++) {
			long P = (long)FC_IDX_RAW(g, i, j, k);
			if (seg) {
				if (r < rend && i - lo[0] >= seg->run[2 * r + 1])
					r++;
				if (r == rend || i - lo[0] < seg->run[2 * r]) {
					double a1 = ia + pt;
					double b1 = 0.0 + (a1 - 1.0) * x[P];
					double Axv = a1 * x[P] - 0.0;
					sr += fabs(b1 - Axv);
					sn += fabs(Axv - a1 * xbar) + fabs(b1 - a1 * xbar) +
					      floor_ * a1;
					continue;
				}
			}
			double snb = an[0][P] + an[1][P] + an[2][P] + an[3][P] +
			             an[4][P] + an[5][P];
			double ax = an[0][P] * x[P - 1] + an[1][P] * x[P + 1] +
			            an[2][P] * x[P - s1] + an[3][P] * x[P + s1] +
			            an[4][P] * x[P - s2] + an[5][P] * x[P + s2];
			/* bounded convection: a control volume whose fluxes do not
			 * balance yet (early iterations, jets through vents) would
			 * get a_P below the sum of its neighbours' coefficients and
			 * lose diagonal dominance; the missing part is moved to both
			 * sides (a_P + d) x = ... + d x_old, which vanishes at
			 * convergence, where the fluxes balance */
			double bx = b[P];
			double a0 = ap[P];
			if (a0 < snb) {
				bx += (snb - a0) * x[P];
				a0 = snb;
			}
			double a1 = a0 * ia + a0 * pt;
			double b1 = bx + (a1 - a0) * x[P];
			double rowsum = a1 - snb;
			double Axv = a1 * x[P] - ax;
			sr += fabs(b1 - Axv);
			sn += fabs(Axv - rowsum * xbar) + fabs(b1 - rowsum * xbar) +
			      floor_ * a1;
			if (ubar) {
				a1 += sgain * a0;
				b1 += sgain * a0 * ubar[P];
			}
			ap[P] = a1;
			b[P] = b1;
			if (D) {
				double A = c == 0 ? Aj :
				           c == 1 ? e->W[0][i] * e->W[2][k] :
				                    e->W[0][i] * e->W[1][j];
				/* SIMPLEC neglects the neighbours' corrections against
				 * its own; a blocked neighbour (solid, baffle) has none,
				 * so its coefficient stays in the denominator (as in
				 * SIMPLE): otherwise D is far too large next to boards
				 * with vent holes and the iteration diverges */
				double sfree = snb;
				if (simplec && masked) {
					const long nb[6] = {P - 1, P + 1, P - s1, P + s1,
					                    P - s2, P + s2};
					for (int q = 0; q < 6; q++)
						if (fc_flow_face_blocked(f, c, nb[q], stc))
							sfree -= an[q][P];
				}
				double den = simplec ? fc_max(a1 - sfree, 1e-3 * a1) : a1;
				D[P] = den > 0 ? A / den : 0.0;
			}
		}
		part[3 * L] = sr;
		part[3 * L + 1] = sn;
		part[3 * L + 2] = 0;
	}
	fc_flow_partial_sum(f, (size_t)nlines, 3, m);
	if (!isfinite(m[0]) || !isfinite(m[1]))
		*res = NAN;
	else if (!(m[0] > 0))
		*res = 0.0;
	else
		*res = m[0] / (m[1] + 1e-300);
	return FC_OK;
}

void fc_flow_fold_scalar(fc_flow *f, const fc_flow_scalar_opts *o,
                         const double *phi, const int lo[3], const int hi[3])
{
	const fc_grid *g = f->g;
	const fc_eqgeo *e = &f->geo[3];
	const long st[3] = {1, g->sx, (long)g->sx * g->sy};
	for (int a = 0; a < 3; a++)
		for (int s = 0; s < 2; s++) {
			if (!g->phys[a][s])
				continue;
			fc_scalar_bc_type t = o->bc[a][s];
			if (t == FC_SBC_AUTO)
				t = f->o.bc[a][s].type == FC_BC_INLET ?
				            FC_SBC_VALUE : FC_SBC_ZERO_GRADIENT;
			double val = o->bc_value[a][s];
			double *nb = f->an[2 * a + s];
			FOR_SIDE(g, a, s, lo, hi, P, id, {
				if (t != FC_SBC_VALUE) {
					f->ap[P] -= nb[P];
					nb[P] = 0;
					if (t == FC_SBC_FLUX) {
						int ta = a == 0 ? 1 : 0, tb = a == 2 ? 1 : 2;
						f->b[P] += val * g->dx[ta][id[ta]] *
						           g->dx[tb][id[tb]];
					}
				} else {
					int idf[3] = {id[0], id[1], id[2]};
					long q = P;
					if (s == 1) {
						idf[a]++;
						q += st[a];
					}
					face_val fv = face_eval(e, phi, f->u[a],
					                        o->gamma_field, o->gamma,
					                        o->scheme, f->o.rho, a,
					                        st[a], q, idf);
					f->ap[P] += fv.D;
					nb[P] = 0;
					if (s == 0)
						f->b[P] += -fv.dc +
						           (2 * fv.D + fc_pos(fv.F)) * val;
					else
						f->b[P] += fv.dc +
						           (2 * fv.D - fc_neg(fv.F)) * val;
				}
			});
		}
}

/* ------------------------------------------------------------------ variable viscosity */

/* The explicit stress of node P = (i, j, k) of component c. */
static inline double visc_row(const fc_flow *f, int c, long P, int i, int j,
                              int k)
{
	const fc_grid *g = f->g;
	const fc_eqgeo *e = &f->geo[c];
	const long st[3] = {1, g->sx, (long)g->sx * g->sy};
	const double *mu = f->mu;
	const long sc = st[c];
	const double *uc = f->u[c];
	const int id[3] = {i, j, k};
	double s = 0;
	for (int a = 0; a < 3; a++) {
		double A = a == 0 ? e->W[1][j] * e->W[2][k] :
		           a == 1 ? e->W[0][i] * e->W[2][k] :
		                    e->W[0][i] * e->W[1][j];
		double lo_, hi_;
		if (a == c) {
			/* faces at the centres of cells i-1 and i */
			int ic = id[c];
			lo_ = mu[P - sc] * (uc[P] - uc[P - sc]) / g->dx[c][ic - 1];
			hi_ = mu[P] * (uc[P + sc] - uc[P]) / g->dx[c][ic];
		} else {
			/* edges: d u_a / d x_c across face i_c */
			const double *ua = f->u[a];
			const long *o = e->gofs[a];
			long sa = st[a];
			double dxc = g->dxc[c][id[c]];
			double ml = 0.25 * ((mu[P + o[0]] + mu[P + o[1]]) +
			                    (mu[P + o[2]] + mu[P + o[3]]));
			double mh = 0.25 * ((mu[P + sa + o[0]] + mu[P + sa + o[1]]) +
			                    (mu[P + sa + o[2]] + mu[P + sa + o[3]]));
			lo_ = ml * (ua[P] - ua[P - sc]) / dxc;
			hi_ = mh * (ua[P + sa] - ua[P + sa - sc]) / dxc;
		}
		s += (hi_ - lo_) * A;
	}
	return s;
}

void fc_flow_visc_transpose(fc_flow *f, int c, const int lo[3], const int hi[3],
                            const fc_lineseg *seg)
{
	const fc_grid *g = f->g;
	const int nj = hi[1] - lo[1], nk = hi[2] - lo[2];
	const long nlines = (long)nj * nk;
#pragma omp parallel for schedule(static) if (nlines * (hi[0] - lo[0]) > f->omp_min)
	for (long L = 0; L < nlines; L++) {
		int j = lo[1] + (int)(L % nj), k = lo[2] + (int)(L / nj);
		int whole[2];
		const int *run;
		const long nrun = fc_lineseg_line(seg, L, whole, hi[0] - lo[0], &run);
		for (long r = 0; r < nrun; r++)
			for (int i = lo[0] + run[2 * r]; i < lo[0] + run[2 * r + 1];
			     i++) {
				long P = (long)FC_IDX_RAW(g, i, j, k);
				f->b[P] += visc_row(f, c, P, i, j, k);
			}
	}
}
