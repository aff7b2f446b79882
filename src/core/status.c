/* Error messages and traces, one per thread. */
#include "fruitcool/core.h"

#include <stdio.h>
#include <string.h>

#define FC_MSG_LEN 2048
#define FC_TRACE_LEN 4096

static _Thread_local char err_msg[FC_MSG_LEN];
static _Thread_local char err_trace[FC_TRACE_LEN];
static _Thread_local fc_status err_code;

static const char *const status_names[FC_STATUS_COUNT] = {
	"FC_OK", "FC_ERR_NOMEM", "FC_ERR_IO", "FC_ERR_PARSE",
	"FC_ERR_ARG", "FC_ERR_DIVERGED", "FC_ERR_INTERNAL",
	"FC_ERR_INTERRUPTED",
};

const char *fc_status_name(fc_status s)
{
	if ((int)s < 0 || s >= FC_STATUS_COUNT)
		return "FC_ERR_UNKNOWN";
	return status_names[s];
}

static void trace_append(const char *file, int line, const char *func)
{
	size_t n = strlen(err_trace);
	if (n + 1 >= sizeof err_trace)
		return;
	/* Only the base name of the source file: traces stay short. */
	const char *base = strrchr(file, '/');
	base = base ? base + 1 : file;
	snprintf(err_trace + n, sizeof err_trace - n, "%s:%d: in %s\n", base,
	         line, func);
}

fc_status fc_error_set(fc_status code, const char *file, int line,
                       const char *func, const char *fmt, ...)
{
	va_list ap;
	va_start(ap, fmt);
	vsnprintf(err_msg, sizeof err_msg, fmt, ap);
	va_end(ap);
	err_trace[0] = '\0';
	err_code = code;
	trace_append(file, line, func);
	return code;
}

void fc_error_push(fc_status code, const char *file, int line, const char *func)
{
	if (err_code == FC_OK) {
		/* A status returned without a message: give it one. */
		err_code = code;
		snprintf(err_msg, sizeof err_msg, "%s", fc_status_name(code));
		err_trace[0] = '\0';
	}
	trace_append(file, line, func);
}

void fc_error_prefix(const char *fmt, ...)
{
	char pre[1024], old[FC_MSG_LEN];
	va_list ap;
	va_start(ap, fmt);
	vsnprintf(pre, sizeof pre, fmt, ap);
	va_end(ap);
	memcpy(old, err_msg, sizeof old);
	size_t np = strlen(pre), no = strlen(old);
	if (np > sizeof err_msg - 1)
		np = sizeof err_msg - 1;
	if (no > sizeof err_msg - 1 - np)
		no = sizeof err_msg - 1 - np;
	memcpy(err_msg, pre, np);
	memcpy(err_msg + np, old, no);
	err_msg[np + no] = '\0';
}

const char *fc_error_message(void) { return err_msg; }
const char *fc_error_trace(void) { return err_trace; }
fc_status fc_error_code(void) { return err_code; }

void fc_error_clear(void)
{
	err_msg[0] = '\0';
	err_trace[0] = '\0';
	err_code = FC_OK;
}
