/**
# heat — heat and water-vapour transfer on a converged flow

Steady energy and vapour transport in the air around the fruit, with the
fruit surfaces at a fixed temperature and vapour density:
\f[ \nabla\cdot(\rho\mathbf{u}T) = \nabla\cdot\Big(\big(\tfrac{k}{c_p}
    + \tfrac{\mu_t}{Pr_t}\big)\nabla T\Big), \qquad
    \nabla\cdot(\mathbf{u}\rho_v) = \nabla\cdot\Big(\big(D_v
    + \tfrac{\mu_t}{\rho\,Sc_t}\big)\nabla\rho_v\Big), \f]
solved with fc_flow_scalar_solve() on the flow's grid and velocity, where
\f$\mu_t = \mu_{\mathrm{eff}} - \mu\f$ is read from the flow's viscosity
field when it is not uniform. Boundary conditions: inlet air at `t_in`
and relative humidity `rh_in`; outlet and symmetry sides zero gradient;
package boards adiabatic and impermeable; fruit surfaces at `t_fruit`
with the vapour density \f$a_w\,\rho_{v,sat}(T_w)\f$ (Magnus formula for
the saturation pressure, Alduchov & Eskridge 1996 @cite{alduchov1996}),
optionally behind a skin resistance. Fruit surfaces enter through the
cut links of `ib` (Shortley–Weller, second order).

**Surface results.** The wall flux of every cut link is distributed over
the triangles of the body it crosses with a conservative Gaussian kernel
(width one cell), which gives the heat flux \f$q\f$ [W m^-2] and
\f$h = q/(T_w - T_{ref})\f$ (\f$T_{ref}\f$ = inlet air temperature, as the
seed paper's Eq. 1) on every triangle (with a per-triangle wall
temperature, `tri_t_wall`, h uses each triangle's own T_w), and likewise the vapour flux and
the mass-transfer coefficient \f$h_m = j/(\rho_{v,w} - \rho_{v,in})\f$
[m/s]. Balances: heat leaving the fruit against the enthalpy rise of the
air between inlet and outlet, and the same for vapour.

**Ownership.** fc_heat_solve() returns a result owned by the caller
(fc_heat_result_destroy()); its arrays belong to it. The flow and ib are
borrowed during the call.
*/
#ifndef FRUITCOOL_HEAT_H
#define FRUITCOOL_HEAT_H

#include "fruitcool/core.h"
#include "fruitcool/flow.h"
#include "fruitcool/ib.h"
#include "fruitcool/params.h"

#ifdef __cplusplus
extern "C" {
#endif

/**
 * Wall diffusivity Γ_w [kg m⁻¹ s⁻¹] of a scalar at the immersed cut link
 * `l` at the wall distance `y` = θL [m] (the link's θ: to the centroid of
 * a cut cell's fluid part by default, fc_ib_opts.scalar_centroid), for the
 * molecular Prandtl (heat) or Schmidt (vapour) number `Pr`: the link's
 * diffusive conductance becomes Γ_w A / y. fc_turb_ib_wall_gamma() is one
 * (Kader's law on the friction velocity of the momentum wall law).
 */
typedef double (*fc_heat_wall_fn)(void *user, const fc_ib_link *l, double y,
                                  double Pr);

/** Options ([heat] and [vapour] sections). Temperatures in °C. */
typedef struct fc_heat_opts {
	double k;          /**< air thermal conductivity [W m^-1 K^-1] */
	double cp;         /**< air specific heat [J kg^-1 K^-1] */
	double prt;        /**< turbulent Prandtl number */
	double t_in;       /**< inlet air temperature [°C] (also T_ref) */
	double t_fruit;    /**< fruit surface temperature [°C] */
	int vapour;        /**< 1: solve water vapour too */
	double dv;         /**< vapour diffusivity in air [m^2 s^-1] */
	double sct;        /**< turbulent Schmidt number */
	double rh_in;      /**< inlet relative humidity [0..1] */
	double aw;         /**< water activity of the fruit surface */
	double skin;       /**< skin resistance to vapour [s m^-1] (0: none) */
	int max_iter;      /**< outer iterations of the scalar solves */
	double tol;        /**< stop when the scalar residuals are below */
	double qtol;       /**< ... and the fruit's heat and vapour flows may
	                        still move by less than this (relative; an
	                        estimate from their last changes, docs/heat.md) */
	int q_every;       /**< iterations between the samples of those flows
	                        (0: 10); a solve warm-started from a nearby
	                        field may sample more often. Not from the
	                        case file. */
	/** Convection scheme of heat and vapour (fc_flow_scheme), -1: the
	 * flow's. FC_SCHEME_MUSCL by default: the bounded scheme that adds the
	 * least numerical diffusion across a thermal layer thinner than the
	 * cells (docs/heat.md). */
	int scheme;
	int sweeps;        /**< line sweeps per outer iteration, or per
	                        application of the preconditioner */
	int krylov;        /**< GMRES iterations at most per outer
	                        iteration, 0: the line sweeps alone */
	double krylov_rtol; /**< GMRES's relative tolerance */
	int precond;       /**< FC_SPRECOND_AUTO (default), _LINES or _PFMG
	                        (fc_flow_scalar_opts.precond) */
	int nbins;         /**< bins of the h / mean(h) histogram */
	double hist_max;   /**< upper end of the histogram [-] (lower is 0) */
	/** Wall law at the fruit surfaces (turbulent flow): NULL keeps the
	 * laminar cut-link conductance D/θ (the default); set by the caller,
	 * not from the case file. The skin resistance acts in series with
	 * it. */
	fc_heat_wall_fn wall_gamma;
	void *wall_user;   /**< first argument of wall_gamma */
	/** With wall_gamma: the fraction of the laminar conductance D/θ
	 * (whose D carries the eddy diffusivity) that a link keeps at least;
	 * FC_IB_WALL_FLOOR by default, 1 the whole, as the momentum links'
	 * fc_ib_opts.wall_floor (docs/turb.md). */
	double wall_floor;
	/** Wall temperature of every surface triangle [°C], all bodies in
	 * the order of fc_ib_body_mesh() (as the result's tri_start): a
	 * fruit whose surface is not isothermal (conjugate cooling). NULL:
	 * `t_fruit` everywhere. Each cut link takes the kernel-weighted mean
	 * of the triangles near its wall point (the adjoint of the flux
	 * distribution). Set by the caller, not from the case file. */
	const double *tri_t_wall;
	/** Temperature field to start from (a grid array, e.g. the last
	 * solve's T): NULL starts from the inlet temperature. */
	const double *t_start;
	/** Called every 10 iterations with the iteration and the residuals
	 * (a progress display); NULL: none. */
	void (*monitor)(void *user, int iter, int max_iter, double res_t,
	                double res_v);
	void *monitor_user;
	/** 1: no warning when max_iter ends the solve (a caller that solves
	 * again from this field, as the conjugate cooling does) */
	int quiet;
	/** 1 (default): first make the flow's face velocities divergence-
	 * free with fc_flow_project() (relative tolerance 1e-9), so that
	 * the scalars are conserved cell by cell and bounded whatever the
	 * flow's convergence; the flow's velocities change by the mass
	 * error its last pressure solve left. 0: transport on the flow as
	 * it is. */
	int project;
} fc_heat_opts;

FC_API void fc_heat_opts_default(fc_heat_opts *o);
FC_API fc_status fc_heat_opts_from_params(const fc_params *p, fc_heat_opts *o);

/** Bytes per cell that fc_heat_solve() allocates beyond the flow's own
 * arrays (its fields and its linear solver: the GMRES basis under the
 * sweeps, or hypre's matrix, PFMG hierarchy and basis), an estimate for
 * fc_flow_opts.extra_bytes_per_cell. */
FC_API double fc_heat_bytes_per_cell(const fc_heat_opts *o);

/** Saturation vapour pressure over water (Magnus, Alduchov & Eskridge
 * 1996) [Pa] at `t` [°C]. */
FC_API double fc_heat_psat(double t);
/** Vapour density [kg m^-3] at relative humidity `rh` and `t` [°C]. */
FC_API double fc_heat_vapour_density(double rh, double t);

/** Per-body results. */
typedef struct fc_heat_body {
	int id;          /**< scene id */
	double area;     /**< surface mesh area [m^2] */
	double q;        /**< heat flow out of the body [W] */
	double h;        /**< area-mean h = q / (area (T_w - T_ref)) [W m^-2 K^-1] */
	double hmin, hmax; /**< extreme triangle h */
	double m;        /**< vapour (moisture) loss [kg s^-1] */
	double hm;       /**< mean mass-transfer coefficient [m s^-1] */
} fc_heat_body;

/** A balance: the flux out of the fruit and the rise of the air stream. */
typedef struct fc_heat_balance {
	double fruit;    /**< out of the fruit [W or kg/s] */
	double air;      /**< outflow minus inflow through the box sides */
	double imbalance; /**< (fruit - air) / fruit */
} fc_heat_balance;

/** The result of fc_heat_solve(). */
typedef struct fc_heat_result {
	int nbody;
	fc_heat_body *body;
	int ntri_total;
	int *tri_start;      /**< nbody + 1 offsets into the per-triangle arrays */
	double *tri_q;       /**< heat flux per triangle [W m^-2] */
	double *tri_h;       /**< h per triangle [W m^-2 K^-1] */
	double *tri_j;       /**< vapour flux per triangle [kg m^-2 s^-1] */
	double *tri_hm;      /**< mass-transfer coefficient per triangle [m s^-1] */
	double *tri_area;    /**< [m^2] */
	const fc_mesh **mesh; /**< borrowed from ib: valid while it lives */
	double area;         /**< all fruit [m^2] */
	double q;            /**< all fruit [W] */
	double h_mean;       /**< area-weighted mean h over all fruit */
	double hm_mean;      /**< area-weighted mean h_m */
	double m;            /**< all fruit [kg s^-1] */
	fc_heat_balance heat, vapour;
	int nbins;
	double hist_max;
	double *hist;        /**< relative frequency (area-weighted) of h / h_mean per bin */
	double *hist_count;  /**< relative frequency by triangle count */
	int iterations;
	double res_t, res_v; /**< final residuals */
	/** 1: the conservative solve was unbounded on this flow (its mass
	 * fluxes do not balance yet) and the continuity sinks were dropped
	 * (fc_flow_scalar_opts.bounded): the balances then carry the flow's
	 * continuity error */
	int bounded;
	double *T;           /**< cell temperature [°C] (grid array, owned) */
	double *rhov;        /**< cell vapour density [kg m^-3] (NULL without vapour) */
} fc_heat_result;

/**
 * Solve steady heat (and vapour) transfer on the current flow `f` with the
 * immersed boundaries `ib` (attached to `f`). FC_ERR_ARG for bad options,
 * FC_ERR_DIVERGED on NaN. Not converging within max_iter is a warning.
 * `*out` is owned by the caller. Collective.
 */
FC_API fc_status fc_heat_solve(fc_flow *f, const fc_ib *ib,
                               const fc_heat_opts *o, fc_heat_result **out);

/**
 * Solve again with the wall temperature of every triangle `tri_t_wall`
 * (as fc_heat_opts.tri_t_wall), starting from the grid field `T` and
 * leaving the result's temperature in it: the step of a coupling that
 * solves the air at every time step. Collective.
 */
FC_API fc_status fc_heat_resolve(fc_flow *f, const fc_ib *ib,
                                 const fc_heat_opts *o,
                                 const double *tri_t_wall, double *T,
                                 fc_heat_result **out);

/** Write all fruit surfaces with per-triangle q, h, j, h_m, h/mean and
 * body id as one .vtp file. FC_ERR_IO. */
FC_API fc_status fc_heat_write_vtp(const fc_heat_result *r, const char *path);
/** Per-fruit CSV table: id, area, q, h, hmin, hmax, m, hm. FC_ERR_IO. */
FC_API fc_status fc_heat_write_table(const fc_heat_result *r,
                                     const char *csv_path);
/** Histogram of h / mean(h) as TSV: bin_lo bin_hi freq_area freq_count. */
FC_API fc_status fc_heat_write_histogram(const fc_heat_result *r,
                                         const char *tsv_path);
FC_API void fc_heat_result_destroy(fc_heat_result **r);

#ifdef __cplusplus
}
#endif
#endif /* FRUITCOOL_HEAT_H */
