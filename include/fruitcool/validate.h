/**
# validate — the built-in verification and validation cases

Each case checks computed quantities against an analytic solution, a
published reference, or a convergence order, and reports one tab-separated
line per quantity:

    case  quantity  value  reference  error  tolerance  PASS|FAIL

`error` is the relative error for `rel` checks, the absolute error for `abs`
checks, and the value itself for bound checks (`min`: value >= reference,
`max`: value <= reference). A case passes when all its lines pass.
*/
#ifndef FRUITCOOL_VALIDATE_H
#define FRUITCOOL_VALIDATE_H

#include "fruitcool/core.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum fc_vv_kind {
	FC_VV_REL, /* |v - ref| <= tol |ref| */
	FC_VV_ABS, /* |v - ref| <= tol */
	FC_VV_MIN, /* v >= ref (tol unused) */
	FC_VV_MAX  /* v <= ref (tol unused) */
} fc_vv_kind;

/** Options of a validation run. */
typedef struct fc_vv_opts {
	const char *workdir; /* scratch folder for files ("" : a temporary one) */
	int verbose;
} fc_vv_opts;

/** Collects the checked quantities of one case. */
typedef struct fc_vv_report {
	const char *case_name;
	FILE *out;   /* where lines go (may be NULL) */
	int checks;
	int failures;
	char workdir[1024];
} fc_vv_report;

/** Record and print one checked quantity; returns 1 when it passes. */
FC_API int fc_vv_check(fc_vv_report *r, const char *quantity, double value,
                       double reference, double tol, fc_vv_kind kind);

typedef fc_status (*fc_vv_fn)(fc_vv_report *r, const fc_vv_opts *o);

typedef struct fc_vv_case {
	const char *name;
	const char *speed; /* "quick" (in make test) or "slow" */
	fc_vv_fn fn;
	const char *description;
} fc_vv_case;

/** Number of cases and the i-th one (NULL past the end). */
FC_API int fc_vv_count(void);
FC_API const fc_vv_case *fc_vv_get(int i);
FC_API const fc_vv_case *fc_vv_find(const char *name);

/**
 * Run one case, printing its lines to `out`. `*passed` is set to 1 when every
 * check passed. A returned error means the case could not run (which counts
 * as a failure).
 */
FC_API fc_status fc_vv_run(const fc_vv_case *c, const fc_vv_opts *o, FILE *out,
                           int *passed);

#ifdef __cplusplus
}
#endif
#endif
