/**
# core — status codes, logging, progress, allocation, random numbers, timers

Every other module rests on this one. It owns:

- **Errors.** Fallible functions return an `fc_status`; a failure carries a
  message and a trace of `file:line:function` frames, kept per thread
  (PETSc's `PetscCall` idea). `FC_CHECK` reports usage errors and is always
  on; `assert()` guards internal invariants only.
- **Logging.** `fc_log()` sends a line to a sink that the host program can
  replace; the library itself never prints and never exits.
- **Progress.** A reporter that draws a bar with rate and ETA when the sink
  is a terminal and writes a line every few seconds otherwise.
- **Allocation.** `fc_malloc(n, size)` checks `n * size` for overflow; a test
  hook makes the N-th allocation fail so that error paths can be exercised.
- **Random numbers.** A counter-based generator (Philox-4x32-10,
  @cite{salmon2011}): the stream of body, fruit or cell `id` under `seed`
  is the same whatever the number of threads or ranks.
- **Timers.** A monotonic wall clock.

The case-file parameters live in `params.h`.
*/
#ifndef FRUITCOOL_CORE_H
#define FRUITCOOL_CORE_H

#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

#ifdef __cplusplus
extern "C" {
#endif

#if defined(FC_BUILDING_LIB) || defined(FC_STATIC)
#define FC_API __attribute__((visibility("default")))
#else
#define FC_API
#endif

#if defined(__GNUC__)
#define FC_PRINTF(f, a) __attribute__((format(printf, f, a)))
#define FC_NODISCARD __attribute__((warn_unused_result))
#else
#define FC_PRINTF(f, a)
#define FC_NODISCARD
#endif

/** pi, since strict C11 has no M_PI. */
#define FC_PI 3.14159265358979323846

/* ------------------------------------------------------------------ status */

/** Result of every fallible call. */
typedef enum fc_status {
	FC_OK = 0,
	FC_ERR_NOMEM,    /**< allocation failed or size overflowed */
	FC_ERR_IO,       /**< a file could not be opened, read or written */
	FC_ERR_PARSE,    /**< malformed input file */
	FC_ERR_ARG,      /**< bad argument or parameter value (usage error) */
	FC_ERR_DIVERGED, /**< an iteration diverged or produced NaN */
	FC_ERR_INTERNAL, /**< a broken invariant: a bug */
	FC_ERR_INTERRUPTED, /**< stopped on request (signal); state was saved */
	FC_STATUS_COUNT
} fc_status;

/** Name of a status ("FC_ERR_IO"); never NULL. */
FC_API const char *fc_status_name(fc_status s);

/**
 * Record a new error: sets the thread's message and starts its trace.
 * Returns `code` so that it can be used as `return fc_error_set(...)`.
 */
FC_API fc_status fc_error_set(fc_status code, const char *file, int line,
                              const char *func, const char *fmt, ...)
	FC_PRINTF(5, 6);

/** Append a frame to the thread's error trace (used by `FC_TRY`). */
FC_API void fc_error_push(fc_status code, const char *file, int line,
                          const char *func);

/** Prefix the current message with context, e.g. a file name. */
FC_API void fc_error_prefix(const char *fmt, ...) FC_PRINTF(1, 2);

/** The message of the last error on this thread ("" when none). */
FC_API const char *fc_error_message(void);

/** The trace of the last error, one `file:line: in func` per line. */
FC_API const char *fc_error_trace(void);

/** The status code of the last recorded error (FC_OK when none). */
FC_API fc_status fc_error_code(void);

/** Forget the last error on this thread. */
FC_API void fc_error_clear(void);

/** Fail with `code` and a formatted message. */
#define FC_FAIL(code, ...) \
	fc_error_set((code), __FILE__, __LINE__, __func__, __VA_ARGS__)

/** Usage check, always compiled: on failure set the message and return. */
#define FC_CHECK(cond, code, ...)                                              \
	do {                                                                   \
		if (!(cond))                                                   \
			return fc_error_set((code), __FILE__, __LINE__,        \
			                    __func__, __VA_ARGS__);            \
	} while (0)

/** Propagate a failure of `expr`, recording this frame in the trace. */
#define FC_TRY(expr)                                                           \
	do {                                                                   \
		fc_status fc_try_s_ = (expr);                                  \
		if (fc_try_s_ != FC_OK) {                                      \
			fc_error_push(fc_try_s_, __FILE__, __LINE__, __func__); \
			return fc_try_s_;                                      \
		}                                                              \
	} while (0)

/** Like FC_TRY but jumps to a cleanup label with `st` set. */
#define FC_TRY_GOTO(st, expr, label)                                           \
	do {                                                                   \
		(st) = (expr);                                                 \
		if ((st) != FC_OK) {                                           \
			fc_error_push((st), __FILE__, __LINE__, __func__);     \
			goto label;                                            \
		}                                                              \
	} while (0)

/** Like FC_CHECK but jumps to a cleanup label with `st` set. */
#define FC_CHECK_GOTO(st, cond, code, label, ...)                              \
	do {                                                                   \
		if (!(cond)) {                                                 \
			(st) = fc_error_set((code), __FILE__, __LINE__,        \
			                    __func__, __VA_ARGS__);            \
			goto label;                                            \
		}                                                              \
	} while (0)

/* ------------------------------------------------------------------ allocation */

/** Allocate `n * size` bytes (checked for overflow); NULL on failure. */
FC_API void *fc_malloc(size_t n, size_t size);
/** Allocate zeroed memory; NULL on failure. */
FC_API void *fc_calloc(size_t n, size_t size);
/** Resize; on failure returns NULL and leaves `p` valid. */
FC_API void *fc_realloc(void *p, size_t n, size_t size);
/** Free memory from fc_malloc/fc_calloc/fc_realloc; NULL is allowed. */
FC_API void fc_free(void *p);
/** Duplicate a string; NULL on failure. */
FC_API char *fc_strdup(const char *s);

/** Test hook: make the `n`-th allocation from now fail (0 turns it off). */
FC_API void fc_alloc_fail_after(long n);

/** Allocate into `*p` or fail with FC_ERR_NOMEM and a message. */
#define FC_ALLOC(p, n)                                                         \
	do {                                                                   \
		(p) = fc_malloc((size_t)(n), sizeof(*(p)));                    \
		if (!(p) && (size_t)(n) > 0)                                   \
			return FC_FAIL(FC_ERR_NOMEM,                           \
			               "out of memory allocating %zu x %zu bytes", \
			               (size_t)(n), sizeof(*(p)));             \
	} while (0)

/** Zero-initialised variant of FC_ALLOC. */
#define FC_CALLOC(p, n)                                                        \
	do {                                                                   \
		(p) = fc_calloc((size_t)(n), sizeof(*(p)));                    \
		if (!(p) && (size_t)(n) > 0)                                   \
			return FC_FAIL(FC_ERR_NOMEM,                           \
			               "out of memory allocating %zu x %zu bytes", \
			               (size_t)(n), sizeof(*(p)));             \
	} while (0)

/* ------------------------------------------------------------------ logging */

typedef enum fc_log_level {
	FC_LOG_ERROR = 0,
	FC_LOG_WARN,
	FC_LOG_INFO,
	FC_LOG_DEBUG,
	FC_LOG_PROGRESS /**< a progress update: the sink may overwrite the line */
} fc_log_level;

/**
 * A log sink receives one message (no trailing newline) with its level.
 * For FC_LOG_PROGRESS, `final` is 1 on the last update of a reporter.
 */
typedef void (*fc_log_sink)(void *user, fc_log_level level, const char *msg,
                            int final);

/** Replace the sink (NULL restores the default, stderr). Not thread-safe. */
FC_API void fc_log_set_sink(fc_log_sink sink, void *user);
/** Messages above `level` are dropped (default FC_LOG_INFO). */
FC_API void fc_log_set_level(fc_log_level level);
FC_API fc_log_level fc_log_get_level(void);
/** Also copy every message (not progress) to an open file (NULL: stop). */
FC_API void fc_log_set_file(FILE *f);
/** Log a formatted message. Thread-safe. */
FC_API void fc_log(fc_log_level level, const char *fmt, ...) FC_PRINTF(2, 3);
/** Log a warning as `file:line: warning: ...` (Basilisk/GCC style). */
FC_API void fc_warn_at(const char *file, int line, const char *fmt, ...)
	FC_PRINTF(3, 4);
#define FC_WARN(...) fc_warn_at(__FILE__, __LINE__, __VA_ARGS__)

/** Whether the default sink writes to a terminal. */
FC_API int fc_log_is_tty(void);

/* ------------------------------------------------------------------ progress */

/**
 * A progress reporter. On a terminal it redraws one line: a bar, percent,
 * rate and ETA; elsewhere it writes a line every `interval_s` seconds
 * (default 5). Create on the stack with fc_progress_begin().
 */
typedef struct fc_progress {
	char label[64];
	double total;      /* work units to do (<= 0: unknown) */
	double done;       /* work units done */
	double t0;         /* start time [s] */
	double t_last;     /* last output time [s] */
	double interval_s; /* minimum seconds between outputs */
	char unit[16];     /* name of a work unit, e.g. "shapes" */
	int active;
} fc_progress;

FC_API void fc_progress_begin(fc_progress *p, const char *label, double total,
                              const char *unit);
/** Report that `done` units are finished; `extra` (may be NULL) is appended. */
FC_API void fc_progress_update(fc_progress *p, double done, const char *extra);
FC_API void fc_progress_end(fc_progress *p, const char *extra);

/* ------------------------------------------------------------------ timers */

/** Monotonic wall-clock time [s]. */
FC_API double fc_time_now(void);

/* ------------------------------------------------------------------ interrupts */

/** Install SIGINT/SIGTERM handlers that only set a flag. */
FC_API void fc_interrupt_install(void);
/** Non-zero once an interrupt was requested. Long loops poll this. */
FC_API int fc_interrupt_requested(void);
/** Request (or, with 0, clear) an interrupt; used by tests and hosts. */
FC_API void fc_interrupt_set(int on);

/* ------------------------------------------------------------------ random numbers */

/**
 * Counter-based random stream: `(seed, stream)` select a stream, a 64-bit
 * counter walks along it. Streams are independent of each other and of the
 * order in which they are used, so that results do not depend on thread or
 * rank count.
 */
typedef struct fc_rng {
	uint64_t seed;
	uint64_t stream;
	uint64_t counter;
	uint32_t buf[4];
	int nbuf;       /* words left in buf */
	int have_gauss; /* a cached normal deviate is in gauss */
	double gauss;
} fc_rng;

/** Start stream `stream` of generator `seed` at its beginning. */
FC_API void fc_rng_init(fc_rng *r, uint64_t seed, uint64_t stream);
/** Next 32 random bits. */
FC_API uint32_t fc_rng_u32(fc_rng *r);
/** Next 64 random bits. */
FC_API uint64_t fc_rng_u64(fc_rng *r);
/** Uniform double in [0, 1) with 53 random bits. */
FC_API double fc_rng_uniform(fc_rng *r);
/** Uniform double in (0, 1): never 0, safe for log(). */
FC_API double fc_rng_uniform_pos(fc_rng *r);
/** Standard normal deviate. */
FC_API double fc_rng_normal(fc_rng *r);
/** Uniform integer in [0, n) without modulo bias; n > 0. */
FC_API uint64_t fc_rng_below(fc_rng *r, uint64_t n);
/** The Philox-4x32-10 block function (exposed for tests). */
FC_API void fc_philox4x32(const uint32_t ctr[4], const uint32_t key[2],
                          uint32_t out[4]);

/* ------------------------------------------------------------------ hashing */

/** FNV-1a 64-bit hash; `h` is the running value (start with FC_HASH_INIT). */
#define FC_HASH_INIT 0xcbf29ce484222325ULL
FC_API uint64_t fc_hash_bytes(uint64_t h, const void *data, size_t n);
FC_API uint64_t fc_hash_str(uint64_t h, const char *s);
/** Hash a whole file; FC_ERR_IO if it cannot be read. */
FC_API fc_status fc_hash_file(const char *path, uint64_t *h);

/* ------------------------------------------------------------------ files */

/**
 * Write-then-rename: open `path`.tmp.PID for writing. fc_file_commit()
 * flushes, closes and renames it over `path`; fc_file_abort() removes it.
 * Earlier results at `path` survive any failure.
 */
typedef struct fc_file {
	FILE *fp;
	char path[4096];
	char tmp[4160];
} fc_file;

FC_API fc_status fc_file_open(fc_file *f, const char *path, int binary);
FC_API fc_status fc_file_commit(fc_file *f);
FC_API void fc_file_abort(fc_file *f);

/** Create a directory and its parents (like mkdir -p). */
FC_API fc_status fc_mkdir_p(const char *path);
/** Remove `path` and, for a folder, everything in it (like rm -rf;
 * links are removed, not followed). A missing path is not an error. */
FC_API fc_status fc_remove_tree(const char *path);
/** Non-zero if `path` exists. */
FC_API int fc_path_exists(const char *path);
/** Find a file of fruitcool's data (models/, reference/) under
 * $FRUITCOOL_DATA, the source tree's data/ or the installed share/fruitcool:
 * the first that exists goes to `path`. FC_ERR_IO naming the places. */
FC_API fc_status fc_data_locate(const char *rel, char *path, size_t n);
/** Join `dir` and `name` into `out` of size `n`; FC_ERR_ARG if too long. */
FC_API fc_status fc_path_join(char *out, size_t n, const char *dir,
                              const char *name);
/** Read a whole file into a NUL-terminated buffer (caller frees). */
FC_API fc_status fc_file_read_all(const char *path, char **data, size_t *len);

/* ------------------------------------------------------------------ numbers */

/** |a - b| <= atol + rtol * max(|a|, |b|). */
FC_API int fc_close(double a, double b, double rtol, double atol);
/** Parse a whole string as a double; 0 on success. */
FC_API int fc_parse_double(const char *s, double *v);
/** Parse a whole string as a long; 0 on success. */
FC_API int fc_parse_long(const char *s, long *v);

/* ------------------------------------------------------------------ statistics */

/**
 * Two-sample Kolmogorov-Smirnov test: the statistic D = sup |F_a - F_b| and
 * its asymptotic p-value (Kolmogorov distribution with the effective size
 * n_a n_b / (n_a + n_b) and Stephens' small-sample correction).
 */
FC_API fc_status fc_ks_2samp(const double *a, int na, const double *b, int nb,
                             double *d, double *p);

/** Make BLAS/LAPACK single-threaded (bitwise-reproducible results). */
FC_API void fc_blas_serial(void);

/** Version string ("0.1.0"). */
FC_API const char *fc_version(void);

#ifdef __cplusplus
}
#endif
#endif /* FRUITCOOL_CORE_H */
