/* Small statistics helpers. */
#include "fruitcool/core.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

static int cmp_double(const void *x, const void *y)
{
	double a = *(const double *)x, b = *(const double *)y;
	return (a > b) - (a < b);
}

fc_status fc_ks_2samp(const double *a, int na, const double *b, int nb,
                      double *d, double *p)
{
	FC_CHECK(na > 0 && nb > 0, FC_ERR_ARG, "KS test needs two samples");
	double *sa = fc_malloc((size_t)na, sizeof *sa);
	double *sb = fc_malloc((size_t)nb, sizeof *sb);
	if (!sa || !sb) {
		fc_free(sa);
		fc_free(sb);
		return FC_FAIL(FC_ERR_NOMEM, "out of memory");
	}
	memcpy(sa, a, (size_t)na * sizeof *sa);
	memcpy(sb, b, (size_t)nb * sizeof *sb);
	qsort(sa, (size_t)na, sizeof *sa, cmp_double);
	qsort(sb, (size_t)nb, sizeof *sb, cmp_double);
	int i = 0, j = 0;
	double dmax = 0;
	while (i < na && j < nb) {
		double x = sa[i] < sb[j] ? sa[i] : sb[j];
		while (i < na && !(sa[i] > x))
			i++;
		while (j < nb && !(sb[j] > x))
			j++;
		double diff = fabs((double)i / na - (double)j / nb);
		if (diff > dmax)
			dmax = diff;
	}
	fc_free(sa);
	fc_free(sb);
	double ne = (double)na * nb / (na + nb), sq = sqrt(ne);
	double lam = (sq + 0.12 + 0.11 / sq) * dmax;
	/* Q_KS(lambda) = 2 sum (-1)^(k-1) exp(-2 k^2 lambda^2) */
	double q = 0;
	if (lam < 0.2) {
		q = 1.0;
	} else {
		for (int k = 1; k <= 200; k++) {
			double term = 2.0 * ((k & 1) ? 1.0 : -1.0) *
			              exp(-2.0 * k * k * lam * lam);
			q += term;
			if (fabs(term) < 1e-12)
				break;
		}
		q = q < 0 ? 0 : (q > 1 ? 1 : q);
	}
	*d = dmax;
	*p = q;
	return FC_OK;
}

/* OpenBLAS's own switch, when the library linked is OpenBLAS. */
extern void openblas_set_num_threads(int n) __attribute__((weak));

void fc_blas_serial(void)
{
	if (openblas_set_num_threads)
		openblas_set_num_threads(1);
}
