/* The registry and reporting of the built-in V&V cases. */
#include "validate/validate_impl.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

static const fc_vv_case cases[] = {
#define FC_CASE(name, speed, fn, desc) {#name, #speed, fn, desc},
#include "validate/cases.def"
#undef FC_CASE
};

#define NCASES ((int)(sizeof cases / sizeof cases[0]))

int fc_vv_count(void) { return NCASES; }

const fc_vv_case *fc_vv_get(int i)
{
	return i >= 0 && i < NCASES ? &cases[i] : NULL;
}

const fc_vv_case *fc_vv_find(const char *name)
{
	for (int i = 0; i < NCASES; i++)
		if (!strcmp(cases[i].name, name))
			return &cases[i];
	return NULL;
}

int fc_vv_check(fc_vv_report *r, const char *quantity, double value,
                double reference, double tol, fc_vv_kind kind)
{
	double err;
	int pass;
	char tols[48];
	switch (kind) {
	case FC_VV_REL:
		err = fabs(value - reference) /
		      (fabs(reference) > 0 ? fabs(reference) : 1.0);
		pass = err <= tol;
		snprintf(tols, sizeof tols, "%.3g", tol);
		break;
	case FC_VV_ABS:
		err = fabs(value - reference);
		pass = err <= tol;
		snprintf(tols, sizeof tols, "%.3g", tol);
		break;
	case FC_VV_MIN:
		err = value;
		pass = value >= reference;
		snprintf(tols, sizeof tols, ">=%.6g", reference);
		break;
	default:
		err = value;
		pass = value <= reference;
		snprintf(tols, sizeof tols, "<=%.6g", reference);
		break;
	}
	if (!isfinite(value))
		pass = 0;
	r->checks++;
	if (!pass)
		r->failures++;
	if (r->out) {
		fprintf(r->out, "%s\t%s\t%.6g\t%.6g\t%.3g\t%s\t%s\n",
		        r->case_name, quantity, value, reference, err, tols,
		        pass ? "PASS" : "FAIL");
		fflush(r->out);
	}
	return pass;
}

fc_status fc_vv_run(const fc_vv_case *c, const fc_vv_opts *o, FILE *out,
                    int *passed)
{
	fc_vv_report r;
	memset(&r, 0, sizeof r);
	r.case_name = c->name;
	r.out = out;
	*passed = 0;
	if (o && o->workdir && o->workdir[0]) {
		FC_TRY(fc_path_join(r.workdir, sizeof r.workdir, o->workdir,
		                    c->name));
	} else {
		const char *tmp = getenv("TMPDIR");
		snprintf(r.workdir, sizeof r.workdir, "%s/fruitcool-validate-%ld/%s",
		         tmp && tmp[0] ? tmp : "/tmp", (long)getpid(), c->name);
	}
	FC_TRY(fc_mkdir_p(r.workdir));
	fc_vv_opts dflt = {0};
	fc_status s = c->fn(&r, o ? o : &dflt);
	if (!(o && o->workdir && o->workdir[0]) && s == FC_OK) {
		/* the temporary folder and what the case wrote in it go
		 * (--workdir keeps a case's files; a case that stopped on an
		 * error keeps them beside its message) */
		char parent[sizeof r.workdir];
		snprintf(parent, sizeof parent, "%s", r.workdir);
		char *sl = strrchr(parent, '/');
		if (sl)
			*sl = 0;
		if (fc_remove_tree(sl ? parent : r.workdir) != FC_OK) {
			fc_log(FC_LOG_WARN, "validate: %s", fc_error_message());
			fc_error_clear();
		}
	}
	if (s != FC_OK) {
		fc_error_push(s, __FILE__, __LINE__, __func__);
		return s;
	}
	if (r.checks == 0)
		return FC_FAIL(FC_ERR_INTERNAL, "case %s checked nothing",
		               c->name);
	*passed = r.failures == 0;
	return FC_OK;
}
