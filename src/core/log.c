/* Logging through a replaceable sink; progress reporting. */
#include "fruitcool/core.h"

#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>

static pthread_mutex_t log_lock = PTHREAD_MUTEX_INITIALIZER;
static fc_log_sink log_sink;
static void *log_user;
static fc_log_level log_level = FC_LOG_INFO;
static FILE *log_file;
static int tty_state = -1;       /* -1: not probed yet */
static char progress_line[512];  /* the bar currently drawn on the terminal */

int fc_log_is_tty(void)
{
	if (tty_state < 0)
		tty_state = isatty(fileno(stderr)) ? 1 : 0;
	return tty_state;
}

static void default_sink(void *user, fc_log_level level, const char *msg,
                         int final)
{
	(void)user;
	static const char *const tag[] = {"error: ", "warning: ", "", "debug: ",
	                                  ""};
	if (level == FC_LOG_PROGRESS) {
		if (fc_log_is_tty()) {
			fprintf(stderr, "\r%s\033[K%s", msg, final ? "\n" : "");
			if (final)
				progress_line[0] = '\0';
			else
				snprintf(progress_line, sizeof progress_line, "%s",
				         msg);
		} else {
			fprintf(stderr, "%s\n", msg);
		}
		fflush(stderr);
		return;
	}
	int redraw = fc_log_is_tty() && progress_line[0];
	if (redraw)
		fputs("\r\033[K", stderr);
	/* Warnings already formatted as file:line: warning: carry their tag. */
	const char *t = tag[level];
	if (level == FC_LOG_WARN && strstr(msg, ": warning: "))
		t = "";
	fprintf(stderr, "%s%s\n", t, msg);
	if (redraw)
		fputs(progress_line, stderr);
	fflush(stderr);
}

void fc_log_set_sink(fc_log_sink sink, void *user)
{
	pthread_mutex_lock(&log_lock);
	log_sink = sink;
	log_user = user;
	pthread_mutex_unlock(&log_lock);
}

void fc_log_set_level(fc_log_level level) { log_level = level; }
fc_log_level fc_log_get_level(void) { return log_level; }

void fc_log_set_file(FILE *f)
{
	pthread_mutex_lock(&log_lock);
	log_file = f;
	pthread_mutex_unlock(&log_lock);
}

/* The log file keeps everything down to the informational lines whatever
 * the terminal's level (a quiet run still leaves a complete log). */
static int file_wants(fc_log_level level)
{
	fc_log_level lf = log_level > FC_LOG_INFO ? log_level : FC_LOG_INFO;
	return level == FC_LOG_PROGRESS || level <= lf;
}

static void log_emit(fc_log_level level, const char *msg, int final)
{
	pthread_mutex_lock(&log_lock);
	fc_log_sink s = log_sink ? log_sink : default_sink;
	if (level <= log_level || level == FC_LOG_PROGRESS)
		s(log_user, level, msg, final);
	if (log_file && file_wants(level) &&
	    (level != FC_LOG_PROGRESS || final)) {
		fprintf(log_file, "%s\n", msg);
		fflush(log_file);
	}
	pthread_mutex_unlock(&log_lock);
}

static void log_v(fc_log_level level, const char *fmt, va_list ap)
{
	if (level > log_level && level != FC_LOG_PROGRESS &&
	    !(log_file && file_wants(level)))
		return;
	char buf[4096];
	vsnprintf(buf, sizeof buf, fmt, ap);
	log_emit(level, buf, 0);
}

void fc_log(fc_log_level level, const char *fmt, ...)
{
	va_list ap;
	va_start(ap, fmt);
	log_v(level, fmt, ap);
	va_end(ap);
}

void fc_warn_at(const char *file, int line, const char *fmt, ...)
{
	if (FC_LOG_WARN > log_level && !log_file)
		return;
	char body[3800], buf[4096];
	va_list ap;
	va_start(ap, fmt);
	vsnprintf(body, sizeof body, fmt, ap);
	va_end(ap);
	const char *base = strrchr(file, '/');
	snprintf(buf, sizeof buf, "%s:%d: warning: %s", base ? base + 1 : file,
	         line, body);
	log_emit(FC_LOG_WARN, buf, 0);
}

/* ---------------------------------------------------------------- progress */

static void fmt_duration(char *out, size_t n, double s)
{
	if (!isfinite(s) || s < 0) {
		snprintf(out, n, "--:--");
	} else if (s < 3600) {
		int m = (int)(s / 60), sec = (int)s % 60;
		snprintf(out, n, "%02d:%02d", m, sec);
	} else {
		int h = (int)(s / 3600), m = ((int)s % 3600) / 60;
		snprintf(out, n, "%dh%02dm", h, m);
	}
}

void fc_progress_begin(fc_progress *p, const char *label, double total,
                       const char *unit)
{
	memset(p, 0, sizeof *p);
	snprintf(p->label, sizeof p->label, "%s", label ? label : "");
	snprintf(p->unit, sizeof p->unit, "%s", unit ? unit : "");
	p->total = total;
	p->t0 = p->t_last = fc_time_now();
	p->interval_s = fc_log_is_tty() ? 0.2 : 5.0;
	p->active = 1;
}

static void progress_emit(fc_progress *p, const char *extra, int final)
{
	double t = fc_time_now(), el = t - p->t0;
	double rate = el > 0 ? p->done / el : 0;
	char line[512], eta[32], elapsed[32];
	fmt_duration(elapsed, sizeof elapsed, el);
	int n = 0;
	if (p->total > 0) {
		double f = p->done / p->total;
		f = f < 0 ? 0 : (f > 1 ? 1 : f);
		fmt_duration(eta, sizeof eta,
		             rate > 0 ? (p->total - p->done) / rate : -1);
		if (fc_log_is_tty() && !final) {
			char bar[31];
			int w = 30, k = (int)(f * w + 0.5);
			for (int i = 0; i < w; i++)
				bar[i] = i < k ? '#' : '.';
			bar[w] = '\0';
			n = snprintf(line, sizeof line,
			             "%s [%s] %5.1f%% %.4g/%.4g %s, %.3g %s/s, "
			             "ETA %s",
			             p->label, bar, 100 * f, p->done, p->total,
			             p->unit, rate, p->unit, eta);
		} else {
			n = snprintf(line, sizeof line,
			             "%s: %.4g/%.4g %s (%.1f%%), %.3g %s/s, "
			             "elapsed %s%s%s",
			             p->label, p->done, p->total, p->unit,
			             100 * f, rate, p->unit, elapsed,
			             final ? "" : ", ETA ", final ? "" : eta);
		}
	} else {
		n = snprintf(line, sizeof line, "%s: %.4g %s, elapsed %s",
		             p->label, p->done, p->unit, elapsed);
	}
	if (extra && extra[0] && n > 0 && (size_t)n < sizeof line)
		snprintf(line + n, sizeof line - (size_t)n, ", %s", extra);
	log_emit(FC_LOG_PROGRESS, line, final);
	p->t_last = t;
}

void fc_progress_update(fc_progress *p, double done, const char *extra)
{
	if (!p->active)
		return;
	p->done = done;
	if (fc_log_get_level() < FC_LOG_INFO)
		return;
	double t = fc_time_now();
	if (t - p->t_last < p->interval_s)
		return;
	progress_emit(p, extra, 0);
}

void fc_progress_end(fc_progress *p, const char *extra)
{
	if (!p->active)
		return;
	if (fc_log_get_level() >= FC_LOG_INFO)
		progress_emit(p, extra, 1);
	p->active = 0;
}
