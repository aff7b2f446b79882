/* Private declarations of the cool module. */
#ifndef FC_COOL_IMPL_H
#define FC_COOL_IMPL_H

#include <math.h>

#include "fruitcool/cool.h"

/* Water vapour: molar mass [kg/mol] and the gas constant [J/(mol K)]. */
#define FC_COOL_MW 0.018015
#define FC_COOL_RGAS 8.314462618
/* NaN as a double (NAN is a float). */
#define FC_COOL_NAN ((double)NAN)

/* One fruit's discretisation and state. Unknowns are node temperatures
 * [degC]; surface elements couple a node to the air. */
typedef struct fc_cool_body {
	int nn;          /* unknowns */
	double *cap;     /* nn heat capacities [J/K] */
	double *mass;    /* nn masses [kg] */
	double *T, *T1, *T2;   /* now, previous step, the one before */
	double *Ta;      /* air balance: the solution for air at 0 degC */
	double *diag0;   /* nn: sum of conduction conductances [W/K] */
	/* radial: g_r[i] couples i and i+1 (nn - 1 values)
	 * voxel: nbr[6 i + f] (-1: none) with conductance nbr_g[6 i + f] */
	double *g_r;
	int *nbr;
	double *nbr_g;   /* voxel: conductance to each neighbour [W/K] */
	int ns;          /* surface elements */
	int *s_node;
	double *s_area, *s_h, *s_hm, *s_d; /* [m^2], [W/m^2K], [m/s], [m] */
	double *s_ts;    /* surface temperature of each element [degC] */
	double *s_ta;    /* air = conjugate: the air temperature each element
	                  * exchanges with [degC] (NULL: t_air) */
	int ncore;       /* nodes averaged for the core temperature */
	int core[8];
	double core_w[8];
	/* CG work (voxel) */
	double *a_diag, *rhs, *r, *z, *p, *q;
	double mass_total, cap_total, volume, area, h_mean, R;
	int layer;       /* slab of the air balance */
	int air_elem;    /* 1: each element exchanges with s_ta */
	/* running integrals and the last flows */
	double q_conv, q_lat, q_resp, m_evap; /* [W], [W], [W], [kg/s] */
	double e_surface, moisture;           /* [J], [kg] */
	double e_latent, e_resp;              /* parts of e_surface [J] */
	double ql_old, qr_old;                /* at the start of the step */
	double t_air;                         /* air seen now [degC] */
	double q_old, m_old;  /* flows at the start of the step */
	double qa, qb;        /* convective flow for air at 0 and 1 degC [W] */
	int cg_iters;
} fc_cool_body;

fc_status fc_cool_body_radial(const fc_cool_opts *o, const fc_cool_fruit *f,
                              fc_cool_body *b);
fc_status fc_cool_body_voxel(const fc_cool_opts *o, const fc_cool_fruit *f,
                             fc_cool_body *b);
void fc_cool_body_free(fc_cool_body *b);

#endif
