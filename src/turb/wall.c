/* Wall laws: Spalding's velocity law, Kader's thermal law, and the
 * effective wall viscosity and diffusivity built on them. Pure functions. */
#include "fruitcool/turb.h"

#include <math.h>

/* Spalding's law, y+ as a function of u+ (kappa 0.41, B 5.2), and its
 * derivative. */
#define FC_WALL_B 5.5
/* exp(-kappa B), computed by the caller once per solve */
static double spalding_e(void)
{
	return exp(-FC_TURB_KAPPA * FC_WALL_B);
}

static double spalding_yp(double up, double E, double *dyp)
{
	const double k = FC_TURB_KAPPA;
	double x = k * up;
	double ex = exp(x);
	if (dyp)
		*dyp = 1 + E * k * (ex - 1 - x - 0.5 * x * x);
	return up + E * (ex - 1 - x - 0.5 * x * x - x * x * x / 6);
}

double fc_wall_uplus(double yp)
{
	if (!(yp > 0))
		return 0.0;
	/* y+(u+) is increasing and convex with y+ >= u+: Newton from the
	 * smaller of the viscous and log-law values converges monotonically */
	double up = fmin(yp, log(fmax(yp, 1.0)) / FC_TURB_KAPPA + FC_WALL_B);
	const double E = spalding_e();
	for (int it = 0; it < 100; it++) {
		double d, r = spalding_yp(up, E, &d) - yp;
		double du = r / d;
		up -= du;
		if (up < 0)
			up = 0.5 * (up + du);
		/* a step from below the root can overshoot: keep exp finite */
		up = fmin(up, log(fmax(yp, 1.0)) / FC_TURB_KAPPA + FC_WALL_B + 10);
		if (fabs(du) <= 1e-14 * (1 + up))
			break;
	}
	return up;
}

double fc_wall_duplus_at(double up)
{
	double d;
	spalding_yp(up, spalding_e(), &d);
	return 1.0 / d;
}

double fc_wall_duplus(double yp)
{
	return fc_wall_duplus_at(fc_wall_uplus(yp));
}

double fc_wall_tplus(double yp, double Pr)
{
	if (!(yp > 0))
		return 0.0;
	double pr3 = cbrt(Pr);
	double beta = (3.85 * pr3 - 1.3) * (3.85 * pr3 - 1.3) + 2.12 * log(Pr);
	double py = Pr * yp;
	double G = 0.01 * py * py * py * py / (1 + 5 * Pr * Pr * Pr * yp);
	/* exp(-1/G) underflows to 0 for tiny G: the viscous sublayer */
	double lay = G > 1e-300 ? exp(-1.0 / G) : 0.0;
	return py * exp(-G) + (2.12 * log(1 + yp) + beta) * lay;
}

double fc_wall_utau(double y, double U, double nu)
{
	if (!(U > 0) || !(y > 0) || !(nu > 0))
		return 0.0;
	/* with Re_y = U y / nu = u+ y+(u+), solve for u+ by Newton: the
	 * left side is increasing and convex in u+, so Newton from above
	 * (the viscous value u+ = sqrt(Re_y) bounds the root from above
	 * because y+ >= u+) converges monotonically */
	double Re = U * y / nu;
	/* start above the root without overflowing exp(kappa u+): the
	 * viscous value, or the log-law value at y+ = Re_y (above the root
	 * since y+ < Re_y there) */
	double up = fmin(sqrt(Re), log(fmax(Re, 1.0)) / FC_TURB_KAPPA + FC_WALL_B);
	if (!(up > 0))
		return 0.0;
	const double E = spalding_e();
	for (int it = 0; it < 200; it++) {
		double d, yp = spalding_yp(up, E, &d);
		double r = up * yp - Re, dr = yp + up * d;
		double du = r / dr;
		up -= du;
		if (!(up > 0))
			return 0.0; /* not reached for finite input */
		if (fabs(du) <= 1e-14 * up)
			break;
	}
	return U / up;
}

double fc_wall_mu_eff(double y, double U, double rho, double mu)
{
	double nu = mu / rho;
	double ut = fc_wall_utau(y, U, nu);
	if (!(ut > 0))
		return mu;
	/* tau_w y / U = rho u_tau^2 y / U = mu y+ / u+ (>= mu): u_tau solves
	 * the law at this U, so u+ = U / u_tau needs no second solve */
	return fmax(mu, rho * ut * ut * y / U);
}

double fc_wall_gamma_eff(double y, double utau, double rho, double mu,
                         double Pr)
{
	double nu = mu / rho;
	double yp = y * utau / nu;
	double tp = fc_wall_tplus(yp, Pr);
	if (!(tp > 0) || yp < 1e-8)
		return mu / Pr;
	/* Gamma_w = rho u_tau y / T+ = (mu / Pr) (Pr y+ / T+) */
	return mu * yp / tp;
}

double fc_wall_h(double y, double U, double rho, double mu, double cp,
                 double Pr)
{
	double ut = fc_wall_utau(y, U, mu / rho);
	return cp * fc_wall_gamma_eff(y, ut, rho, mu, Pr) / y;
}
