/* fruitcool validate: run the built-in V&V cases. */
#include "cli/cli.h"

#include <stdio.h>
#include <string.h>

int cli_cmd_validate(int argc, char **argv)
{
	cli_args a;
	cli_args_init(&a, "validate", argc, argv);
	const char *opt, *workdir = NULL;
	int list = 0, all = 0;
	while (cli_next_opt(&a, &opt)) {
		if (!strcmp(opt, "--list"))
			list = 1;
		else if (!strcmp(opt, "--all"))
			all = 1;
		else if (!strcmp(opt, "--workdir")) {
			if (!(workdir = cli_opt_value(&a, opt)))
				return CLI_USAGE;
		} else
			return cli_usage("validate", "unknown option %s", opt);
	}
	int ncase = fc_vv_count();
	if (list) {
		for (int i = 0; i < ncase; i++) {
			const fc_vv_case *c = fc_vv_get(i);
			printf("%-20s %-6s %s\n", c->name, c->speed,
			       c->description);
		}
		return CLI_OK;
	}
	const fc_vv_case *todo[256];
	int ntodo = 0;
	if (a.i < argc) {
		for (int k = a.i; k < argc; k++) {
			const fc_vv_case *c = fc_vv_find(argv[k]);
			if (!c)
				return cli_usage("validate",
				                 "unknown case '%s' (--list names them)",
				                 argv[k]);
			if (ntodo < 256)
				todo[ntodo++] = c;
		}
	} else {
		for (int i = 0; i < ncase && ntodo < 256; i++)
			if (all || !strcmp(fc_vv_get(i)->speed, "quick"))
				todo[ntodo++] = fc_vv_get(i);
	}
	fc_vv_opts o = {workdir, fc_log_get_level() >= FC_LOG_DEBUG};
	printf("case\tquantity\tvalue\treference\terror\ttolerance\tresult\n");
	int failed = 0;
	for (int k = 0; k < ntodo; k++) {
		int passed = 0;
		double t0 = fc_time_now();
		fc_status s = fc_vv_run(todo[k], &o, stdout, &passed);
		if (s != FC_OK) {
			fc_log(FC_LOG_ERROR, "case %s could not run: %s",
			       todo[k]->name, fc_error_message());
			printf("%s\t(run)\tnan\tnan\tnan\t-\tFAIL\n",
			       todo[k]->name);
			if (s == FC_ERR_INTERRUPTED)
				return CLI_INTERRUPTED;
			passed = 0;
		}
		fc_log(FC_LOG_INFO, "%s: %s (%.1f s)", todo[k]->name,
		       passed ? "PASS" : "FAIL", fc_time_now() - t0);
		failed += !passed;
	}
	if (ntodo > 1)
		fc_log(FC_LOG_INFO, "%d of %d cases passed", ntodo - failed,
		       ntodo);
	return failed ? CLI_FAIL : CLI_OK;
}
