/* Case-file arguments shared by the commands that run a case. */
#include "cli/cli.h"

#include <string.h>

int cli_case_args(const char *cmd, int argc, char **argv, fc_params *p,
                  char *out, size_t n)
{
	fc_params_default(p);
	const char *case_path = NULL, *outdir = NULL, *opt;
	const char *sets[256];
	int nset = 0;
	cli_args a;
	cli_args_init(&a, cmd, argc, argv);
	for (;;) {
		if (cli_next_opt(&a, &opt)) {
			if (!strcmp(opt, "--out")) {
				if (!(outdir = cli_opt_value(&a, opt)))
					return CLI_USAGE;
			} else if (!strcmp(opt, "--set")) {
				const char *v = cli_opt_value(&a, opt);
				if (!v)
					return CLI_USAGE;
				if (nset < 256)
					sets[nset++] = v;
			} else {
				return cli_usage(cmd, "unknown option %s", opt);
			}
		} else if (a.i < argc) {
			if (case_path)
				return cli_usage(cmd, "one case file only ('%s'?)",
				                 argv[a.i]);
			case_path = argv[a.i++];
		} else {
			break;
		}
	}
	if (!case_path)
		return cli_usage(cmd, "give a case file (CASE.ini)");
	fc_status s = fc_params_load(p, case_path);
	for (int i = 0; s == FC_OK && i < nset; i++)
		s = fc_params_set(p, sets[i]);
	if (s != FC_OK)
		return cli_fail(s);
	if (outdir) {
		snprintf(out, n, "%s", outdir);
	} else {
		const char *b = strrchr(case_path, '/');
		b = b ? b + 1 : case_path;
		size_t L = strlen(b);
		if (L > 4 && !strcmp(b + L - 4, ".ini"))
			L -= 4;
		snprintf(out, n, "runs/%.*s", (int)L, b);
	}
	return CLI_OK;
}

int cli_write_used_case(const fc_params *p, const char *out)
{
	char path[4200];
	fc_status s = fc_mkdir_p(out);
	if (s == FC_OK)
		s = fc_path_join(path, sizeof path, out, "case.used.ini");
	fc_file f;
	if (s == FC_OK)
		s = fc_file_open(&f, path, 0);
	if (s == FC_OK) {
		s = fc_params_write(p, f.fp, NULL);
		if (s == FC_OK)
			s = fc_file_commit(&f);
		else
			fc_file_abort(&f);
	}
	return s == FC_OK ? CLI_OK : cli_fail(s);
}
