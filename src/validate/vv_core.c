/* Validation of core: the random-number generator's statistics. */
#include "validate/validate_impl.h"

#include <math.h>

fc_status fc_vv_rng_uniform(fc_vv_report *r, const fc_vv_opts *o)
{
	(void)o;
	const int n = 1000000;
	fc_rng g;
	fc_rng_init(&g, 12345, 0);
	double s1 = 0, s2 = 0, n1 = 0, n2 = 0, n4 = 0;
	for (int i = 0; i < n; i++) {
		double u = fc_rng_uniform(&g);
		s1 += u;
		s2 += u * u;
		double z = fc_rng_normal(&g);
		n1 += z;
		n2 += z * z;
		n4 += z * z * z * z;
	}
	/* Standard errors: uniform mean 0.29/sqrt(n); normal var sqrt(2/n). */
	fc_vv_check(r, "uniform_mean", s1 / n, 0.5, 5 * 0.2887 / sqrt(n),
	            FC_VV_ABS);
	fc_vv_check(r, "uniform_var", s2 / n - (s1 / n) * (s1 / n), 1.0 / 12,
	            5 * 0.0745 / sqrt(n), FC_VV_ABS);
	fc_vv_check(r, "normal_mean", n1 / n, 0.0, 5 / sqrt(n), FC_VV_ABS);
	fc_vv_check(r, "normal_var", n2 / n, 1.0, 5 * sqrt(2.0 / n), FC_VV_ABS);
	fc_vv_check(r, "normal_kurtosis", n4 / n, 3.0, 5 * sqrt(96.0 / n),
	            FC_VV_ABS);
	/* Neighbouring streams are uncorrelated. */
	fc_rng a, b;
	fc_rng_init(&a, 7, 100);
	fc_rng_init(&b, 7, 101);
	double sab = 0;
	for (int i = 0; i < n; i++)
		sab += (fc_rng_uniform(&a) - 0.5) * (fc_rng_uniform(&b) - 0.5);
	fc_vv_check(r, "stream_correlation", sab / n / (1.0 / 12), 0.0,
	            5 / sqrt(n), FC_VV_ABS);
	return FC_OK;
}
