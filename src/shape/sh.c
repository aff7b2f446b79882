/* Real spherical harmonics: basis, Fibonacci directions, least-squares fit,
 * Gauss-Legendre quadrature on the sphere. */
#include "shape/shape_impl.h"

#include <lapacke.h>
#include <math.h>
#include <string.h>

/* Orthonormal real SH without the Condon-Shortley phase. The associated
 * Legendre functions are carried divided by sin^m(theta) and multiplied by
 * Re/Im (x + iy)^m = sin^m(theta) (cos m phi, sin m phi), which keeps the
 * recurrence free of trigonometry and exact at the poles. */
void fc_sh_basis(int degree, fc_vec3 u, double *y)
{
	const double z = u.z;
	double pmm = sqrt(1.0 / (4.0 * FC_PI)); /* K_m^m P_m^m / s^m */
	double cr = 1.0, ci = 0.0;               /* (x + iy)^m */
	for (int m = 0; m <= degree; m++) {
		if (m > 0) {
			pmm *= sqrt((2.0 * m + 1.0) / (2.0 * m));
			double ncr = cr * u.x - ci * u.y;
			ci = cr * u.y + ci * u.x;
			cr = ncr;
		}
		double p2 = 0, p1 = 0; /* p_{l-2}, p_{l-1} */
		for (int l = m; l <= degree; l++) {
			double p;
			if (l == m) {
				p = pmm;
			} else if (l == m + 1) {
				p = sqrt(2.0 * m + 3.0) * z * pmm;
			} else {
				double l2 = (double)l * l, m2 = (double)m * m;
				double a = sqrt((4.0 * l2 - 1.0) / (l2 - m2));
				double lm1 = (double)(l - 1) * (l - 1);
				double b = sqrt((lm1 - m2) / (4.0 * lm1 - 1.0));
				p = a * (z * p1 - b * p2);
			}
			if (m == 0) {
				y[fc_sh_index(l, 0)] = p;
			} else {
				y[fc_sh_index(l, m)] = FC_SQRT2 * p * cr;
				y[fc_sh_index(l, -m)] = FC_SQRT2 * p * ci;
			}
			p2 = p1;
			p1 = p;
		}
	}
}

void fc_sphere_fibonacci(int n, fc_vec3 *dirs)
{
	/* Golden-angle spiral with points at the centres of equal-area bands. */
	const double ga = FC_PI * (3.0 - sqrt(5.0));
	for (int i = 0; i < n; i++) {
		double z = 1.0 - (2.0 * i + 1.0) / n;
		double s = sqrt(fmax(0.0, 1.0 - z * z));
		double a = ga * i;
		dirs[i] = fc_v3(s * cos(a), s * sin(a), z);
	}
}

fc_status fc_sh_fit(int degree, const fc_vec3 *dirs, int n, const double *r,
                    int nrhs, double *coef)
{
	const int nc = fc_sh_count(degree);
	FC_CHECK(degree >= 0 && degree <= FC_SH_MAX_DEGREE, FC_ERR_ARG,
	         "spherical-harmonic degree %d outside [0, %d]", degree,
	         FC_SH_MAX_DEGREE);
	FC_CHECK(n >= nc, FC_ERR_ARG,
	         "%d directions cannot determine %d coefficients (degree %d)",
	         n, nc, degree);
	FC_CHECK(nrhs >= 1, FC_ERR_ARG, "nothing to fit");
	double *a, *b;
	a = fc_malloc((size_t)n * nc, sizeof *a);
	b = fc_malloc((size_t)n * nrhs, sizeof *b);
	if (!a || !b) {
		fc_free(a);
		fc_free(b);
		return FC_FAIL(FC_ERR_NOMEM, "out of memory in SH fit (%d x %d)",
		               n, nc);
	}
	double *y = fc_malloc((size_t)nc, sizeof *y);
	if (!y) {
		fc_free(a);
		fc_free(b);
		return FC_FAIL(FC_ERR_NOMEM, "out of memory");
	}
	/* Column-major design matrix: a[j*n + i] = Y_j(u_i). */
	for (int i = 0; i < n; i++) {
		fc_sh_basis(degree, dirs[i], y);
		for (int j = 0; j < nc; j++)
			a[(size_t)j * n + i] = y[j];
	}
	fc_free(y);
	memcpy(b, r, (size_t)n * nrhs * sizeof *b);
	/* results must not depend on the thread count (a threaded BLAS sums
	 * in another order): these problems are small, run them serially */
	fc_blas_serial();
	lapack_int info = LAPACKE_dgels(LAPACK_COL_MAJOR, 'N', n, nc, nrhs, a,
	                                n, b, n);
	fc_free(a);
	if (info != 0) {
		fc_free(b);
		return FC_FAIL(FC_ERR_INTERNAL,
		               "least-squares SH fit failed (LAPACK info %d): "
		               "directions do not span degree %d",
		               (int)info, degree);
	}
	for (int k = 0; k < nrhs; k++)
		memcpy(coef + (size_t)k * nc, b + (size_t)k * n,
		       (size_t)nc * sizeof *coef);
	fc_free(b);
	return FC_OK;
}

void fc_gauss_legendre(int n, double *x, double *w)
{
	/* Newton iteration on P_n from Chebyshev-like first guesses. */
	for (int i = 0; i < (n + 1) / 2; i++) {
		double z = cos(FC_PI * (i + 0.75) / (n + 0.5)), pp = 1;
		for (int it = 0; it < 100; it++) {
			double p1 = 1.0, p2 = 0.0;
			for (int j = 1; j <= n; j++) {
				double p3 = p2;
				p2 = p1;
				p1 = ((2.0 * j - 1.0) * z * p2 - (j - 1.0) * p3) / j;
			}
			pp = n * (z * p1 - p2) / (z * z - 1.0);
			double dz = p1 / pp;
			z -= dz;
			if (fabs(dz) < 1e-15)
				break;
		}
		x[i] = z;
		x[n - 1 - i] = -z;
		w[i] = w[n - 1 - i] = 2.0 / ((1.0 - z * z) * pp * pp);
	}
}

double fc_sphere_quadrature(int nt, int np, double (*f)(void *, fc_vec3),
                            void *user)
{
	double xs[FC_QUAD_MAX], ws[FC_QUAD_MAX];
	if (nt > FC_QUAD_MAX)
		nt = FC_QUAD_MAX;
	fc_gauss_legendre(nt, xs, ws);
	double sum = 0;
	for (int i = 0; i < nt; i++) {
		double z = xs[i], s = sqrt(fmax(0.0, 1.0 - z * z)), row = 0;
		for (int j = 0; j < np; j++) {
			double ph = 2.0 * FC_PI * (j + 0.5) / np;
			row += f(user, fc_v3(s * cos(ph), s * sin(ph), z));
		}
		sum += ws[i] * row * (2.0 * FC_PI / np);
	}
	return sum;
}

fc_status fc_sh_projector_create(int degree, int n, fc_sh_projector **out)
{
	*out = NULL;
	const int nc = fc_sh_count(degree);
	FC_CHECK(degree >= 0 && degree <= FC_SH_MAX_DEGREE && n >= nc, FC_ERR_ARG,
	         "SH projector: %d directions cannot fit degree %d", n, degree);
	fc_sh_projector *p;
	FC_CALLOC(p, 1);
	p->degree = degree;
	p->n = n;
	p->dirs = fc_malloc((size_t)n, sizeof *p->dirs);
	p->pinv = fc_malloc((size_t)nc * n, sizeof *p->pinv);
	double *eye = fc_calloc((size_t)n * n, sizeof *eye);
	double *x = fc_malloc((size_t)nc * n, sizeof *x);
	fc_status st = FC_OK;
	if (!p->dirs || !p->pinv || !eye || !x) {
		st = FC_FAIL(FC_ERR_NOMEM, "out of memory for an SH projector");
		goto done;
	}
	fc_sphere_fibonacci(n, p->dirs);
	/* min || A X - I ||: X = A^+ (nc x n); column j of I is e_j */
	for (int j = 0; j < n; j++)
		eye[(size_t)j * n + j] = 1.0;
	st = fc_sh_fit(degree, p->dirs, n, eye, n, x);
	if (st != FC_OK)
		goto done;
	/* x holds coefficient vectors column by column: x[j*nc + i] =
	 * (A^+)_{i j}; store row-major for the matrix-vector product */
	for (int j = 0; j < n; j++)
		for (int i = 0; i < nc; i++)
			p->pinv[(size_t)i * n + j] = x[(size_t)j * nc + i];
done:
	fc_free(eye);
	fc_free(x);
	if (st != FC_OK)
		fc_sh_projector_destroy(&p);
	*out = p;
	return st;
}

void fc_sh_projector_destroy(fc_sh_projector **p)
{
	if (!p || !*p)
		return;
	fc_free((*p)->dirs);
	fc_free((*p)->pinv);
	fc_free(*p);
	*p = NULL;
}

void fc_sh_projector_apply(const fc_sh_projector *p, const double *r,
                           double *coef)
{
	const int nc = fc_sh_count(p->degree);
	for (int i = 0; i < nc; i++) {
		const double *row = p->pinv + (size_t)i * p->n;
		double s = 0;
		for (int j = 0; j < p->n; j++)
			s += row[j] * r[j];
		coef[i] = s;
	}
}
