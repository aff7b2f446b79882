/* Time, interrupts, hashing, files and small number helpers. */
#include "fruitcool/core.h"

#include <dirent.h>
#include <errno.h>
#include <math.h>
#include <signal.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

const char *fc_version(void) { return "0.1.0"; }

double fc_time_now(void)
{
	struct timespec ts;
	clock_gettime(CLOCK_MONOTONIC, &ts);
	return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* ---------------------------------------------------------------- interrupts */

static volatile sig_atomic_t interrupt_flag;

static void on_signal(int sig)
{
	(void)sig;
	interrupt_flag = 1;
}

void fc_interrupt_install(void)
{
	struct sigaction sa;
	memset(&sa, 0, sizeof sa);
	sa.sa_handler = on_signal;
	sigemptyset(&sa.sa_mask);
	sigaction(SIGINT, &sa, NULL);
	sigaction(SIGTERM, &sa, NULL);
}

int fc_interrupt_requested(void) { return interrupt_flag != 0; }
void fc_interrupt_set(int on) { interrupt_flag = on ? 1 : 0; }

/* ---------------------------------------------------------------- hashing */

uint64_t fc_hash_bytes(uint64_t h, const void *data, size_t n)
{
	const unsigned char *p = data;
	for (size_t i = 0; i < n; i++) {
		h ^= p[i];
		h *= 0x100000001b3ULL;
	}
	return h;
}

uint64_t fc_hash_str(uint64_t h, const char *s)
{
	return fc_hash_bytes(h, s, strlen(s) + 1);
}

fc_status fc_hash_file(const char *path, uint64_t *h)
{
	FILE *f = fopen(path, "rb");
	FC_CHECK(f, FC_ERR_IO, "%s: cannot open: %s", path, strerror(errno));
	unsigned char buf[65536];
	size_t n;
	uint64_t v = FC_HASH_INIT;
	while ((n = fread(buf, 1, sizeof buf, f)) > 0)
		v = fc_hash_bytes(v, buf, n);
	int err = ferror(f);
	fclose(f);
	FC_CHECK(!err, FC_ERR_IO, "%s: read error", path);
	*h = v;
	return FC_OK;
}

/* ---------------------------------------------------------------- files */

fc_status fc_file_open(fc_file *f, const char *path, int binary)
{
	memset(f, 0, sizeof *f);
	FC_CHECK(strlen(path) < sizeof f->path, FC_ERR_ARG,
	         "path too long: %.64s...", path);
	snprintf(f->path, sizeof f->path, "%s", path);
	snprintf(f->tmp, sizeof f->tmp, "%s.tmp.%ld", path, (long)getpid());
	f->fp = fopen(f->tmp, binary ? "wb" : "w");
	FC_CHECK(f->fp, FC_ERR_IO, "%s: cannot create: %s", f->tmp,
	         strerror(errno));
	return FC_OK;
}

fc_status fc_file_commit(fc_file *f)
{
	FC_CHECK(f->fp, FC_ERR_INTERNAL, "%s: file not open", f->path);
	int bad = ferror(f->fp);
	bad |= fflush(f->fp) != 0;
	bad |= fclose(f->fp) != 0;
	f->fp = NULL;
	if (bad) {
		remove(f->tmp);
		return FC_FAIL(FC_ERR_IO, "%s: write failed (disk full?)",
		               f->path);
	}
	if (rename(f->tmp, f->path) != 0) {
		int e = errno;
		remove(f->tmp);
		return FC_FAIL(FC_ERR_IO, "%s: cannot rename into place: %s",
		               f->path, strerror(e));
	}
	return FC_OK;
}

void fc_file_abort(fc_file *f)
{
	if (f->fp) {
		fclose(f->fp);
		f->fp = NULL;
		remove(f->tmp);
	}
}

int fc_path_exists(const char *path)
{
	struct stat st;
	return stat(path, &st) == 0;
}

fc_status fc_mkdir_p(const char *path)
{
	char buf[4096];
	size_t n = strlen(path);
	FC_CHECK(n > 0 && n < sizeof buf, FC_ERR_ARG, "bad directory name");
	memcpy(buf, path, n + 1);
	for (size_t i = 1; i <= n; i++) {
		if (buf[i] != '/' && buf[i] != '\0')
			continue;
		char c = buf[i];
		buf[i] = '\0';
		if (mkdir(buf, 0777) != 0 && errno != EEXIST)
			return FC_FAIL(FC_ERR_IO, "%s: cannot create directory: %s",
			               buf, strerror(errno));
		buf[i] = c;
	}
	struct stat st;
	FC_CHECK(stat(path, &st) == 0 && S_ISDIR(st.st_mode), FC_ERR_IO,
	         "%s: not a directory", path);
	return FC_OK;
}

fc_status fc_remove_tree(const char *path)
{
	struct stat st;
	if (lstat(path, &st) != 0)
		return errno == ENOENT ? FC_OK :
		       FC_FAIL(FC_ERR_IO, "%s: %s", path, strerror(errno));
	/* a link is removed, never followed */
	if (S_ISDIR(st.st_mode)) {
		DIR *d = opendir(path);
		if (!d)
			return FC_FAIL(FC_ERR_IO, "%s: cannot open folder: %s", path,
			               strerror(errno));
		fc_status s = FC_OK;
		struct dirent *e;
		while (s == FC_OK && (e = readdir(d)) != NULL) {
			if (!strcmp(e->d_name, ".") || !strcmp(e->d_name, ".."))
				continue;
			char sub[4096];
			s = fc_path_join(sub, sizeof sub, path, e->d_name);
			if (s == FC_OK)
				s = fc_remove_tree(sub);
		}
		closedir(d);
		FC_TRY(s);
		FC_CHECK(rmdir(path) == 0, FC_ERR_IO, "%s: cannot remove folder: %s",
		         path, strerror(errno));
		return FC_OK;
	}
	FC_CHECK(unlink(path) == 0, FC_ERR_IO, "%s: cannot remove: %s", path,
	         strerror(errno));
	return FC_OK;
}

fc_status fc_path_join(char *out, size_t n, const char *dir, const char *name)
{
	int k;
	if (!dir || !dir[0] || name[0] == '/')
		k = snprintf(out, n, "%s", name);
	else
		k = snprintf(out, n, "%s%s%s", dir,
		             dir[strlen(dir) - 1] == '/' ? "" : "/", name);
	FC_CHECK(k >= 0 && (size_t)k < n, FC_ERR_ARG, "path too long: %s/%s",
	         dir, name);
	return FC_OK;
}

fc_status fc_file_read_all(const char *path, char **data, size_t *len)
{
	*data = NULL;
	if (len)
		*len = 0;
	FILE *f = fopen(path, "rb");
	FC_CHECK(f, FC_ERR_IO, "%s: cannot open: %s", path, strerror(errno));
	size_t cap = 65536, n = 0;
	char *buf = fc_malloc(cap, 1);
	if (!buf) {
		fclose(f);
		return FC_FAIL(FC_ERR_NOMEM, "%s: out of memory", path);
	}
	for (;;) {
		if (n + 1 >= cap) {
			char *nb = fc_realloc(buf, cap, 2);
			if (!nb) {
				fc_free(buf);
				fclose(f);
				return FC_FAIL(FC_ERR_NOMEM, "%s: out of memory",
				               path);
			}
			buf = nb;
			cap *= 2;
		}
		size_t k = fread(buf + n, 1, cap - n - 1, f);
		n += k;
		if (k == 0)
			break;
	}
	int err = ferror(f);
	fclose(f);
	if (err) {
		fc_free(buf);
		return FC_FAIL(FC_ERR_IO, "%s: read error", path);
	}
	buf[n] = '\0';
	*data = buf;
	if (len)
		*len = n;
	return FC_OK;
}

/* ---------------------------------------------------------------- numbers */

int fc_close(double a, double b, double rtol, double atol)
{
	if (isnan(a) || isnan(b))
		return 0;
	double d = fabs(a - b), m = fmax(fabs(a), fabs(b));
	return d <= atol + rtol * m;
}

int fc_parse_double(const char *s, double *v)
{
	char *end;
	errno = 0;
	while (*s == ' ' || *s == '\t')
		s++;
	if (!*s)
		return -1;
	double x = strtod(s, &end);
	while (*end == ' ' || *end == '\t')
		end++;
	if (*end || errno == ERANGE || !isfinite(x))
		return -1;
	*v = x;
	return 0;
}

int fc_parse_long(const char *s, long *v)
{
	char *end;
	errno = 0;
	while (*s == ' ' || *s == '\t')
		s++;
	if (!*s)
		return -1;
	long x = strtol(s, &end, 10);
	while (*end == ' ' || *end == '\t')
		end++;
	if (*end || errno == ERANGE)
		return -1;
	*v = x;
	return 0;
}

fc_status fc_data_locate(const char *rel, char *path, size_t n)
{
	const char *roots[3] = {getenv("FRUITCOOL_DATA"), FC_DATA_DIR,
	                        FC_INSTALL_DATA_DIR};
	for (int i = 0; i < 3; i++) {
		if (!roots[i] || !roots[i][0])
			continue;
		if (fc_path_join(path, n, roots[i], rel) == FC_OK &&
		    fc_path_exists(path))
			return FC_OK;
	}
	return FC_FAIL(FC_ERR_IO,
	               "no data file %s under $FRUITCOOL_DATA, %s or %s", rel,
	               FC_DATA_DIR, FC_INSTALL_DATA_DIR);
}
