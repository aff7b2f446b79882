/* core: status and traces, allocation hook, RNG, files, KS test. */
#include "fc_test.h"

#include <string.h>
#include <unistd.h>

static fc_status inner(int x)
{
	FC_CHECK(x > 0, FC_ERR_ARG, "x = %d must be positive", x);
	return FC_OK;
}

static fc_status outer(int x)
{
	FC_TRY(inner(x));
	return FC_OK;
}

static void test_status_trace(void **state)
{
	(void)state;
	fc_error_clear();
	assert_int_equal(outer(1), FC_OK);
	assert_int_equal(outer(-2), FC_ERR_ARG);
	assert_string_equal(fc_error_message(), "x = -2 must be positive");
	assert_int_equal(fc_error_code(), FC_ERR_ARG);
	const char *t = fc_error_trace();
	assert_non_null(strstr(t, "in inner"));
	assert_non_null(strstr(t, "in outer"));
	assert_true(strstr(t, "in inner") < strstr(t, "in outer"));
	fc_error_prefix("case.ini: ");
	assert_string_equal(fc_error_message(),
	                    "case.ini: x = -2 must be positive");
	assert_string_equal(fc_status_name(FC_ERR_PARSE), "FC_ERR_PARSE");
	assert_string_equal(fc_status_name((fc_status)99), "FC_ERR_UNKNOWN");
	fc_error_clear();
	assert_string_equal(fc_error_message(), "");
}

static void test_alloc(void **state)
{
	(void)state;
	void *p = fc_malloc(SIZE_MAX / 2, 4); /* overflow */
	assert_null(p);
	fc_alloc_fail_after(2);
	void *a = fc_malloc(4, 4);
	void *b = fc_malloc(4, 4);
	void *c = fc_malloc(4, 4);
	assert_non_null(a);
	assert_null(b);
	assert_non_null(c);
	fc_free(a);
	fc_free(c);
	fc_free(NULL);
	char *s = fc_strdup("apple");
	assert_string_equal(s, "apple");
	fc_free(s);
}

static void test_philox_kat(void **state)
{
	(void)state;
	/* Known-answer vectors of Random123's tests/kat_vectors. */
	const uint32_t c1[4] = {0, 0, 0, 0}, k1[2] = {0, 0};
	const uint32_t e1[4] = {0x6627e8d5, 0xe169c58d, 0xbc57ac4c, 0x9b00dbd8};
	const uint32_t c2[4] = {~0u, ~0u, ~0u, ~0u}, k2[2] = {~0u, ~0u};
	const uint32_t e2[4] = {0x408f276d, 0x41c83b0e, 0xa20bc7c6, 0x6d5451fd};
	const uint32_t c3[4] = {0x243f6a88, 0x85a308d3, 0x13198a2e, 0x03707344};
	const uint32_t k3[2] = {0xa4093822, 0x299f31d0};
	const uint32_t e3[4] = {0xd16cfe09, 0x94fdcceb, 0x5001e420, 0x24126ea1};
	uint32_t o[4];
	fc_philox4x32(c1, k1, o);
	assert_memory_equal(o, e1, sizeof o);
	fc_philox4x32(c2, k2, o);
	assert_memory_equal(o, e2, sizeof o);
	fc_philox4x32(c3, k3, o);
	assert_memory_equal(o, e3, sizeof o);
}

static void test_rng_streams(void **state)
{
	(void)state;
	fc_rng a, b;
	fc_rng_init(&a, 42, 7);
	fc_rng_init(&b, 42, 7);
	for (int i = 0; i < 100; i++)
		assert_int_equal(fc_rng_u32(&a), fc_rng_u32(&b));
	fc_rng_init(&b, 42, 8);
	fc_rng_init(&a, 42, 7);
	int same = 0;
	for (int i = 0; i < 100; i++)
		same += fc_rng_u32(&a) == fc_rng_u32(&b);
	assert_true(same < 3);
	for (int i = 0; i < 10000; i++) {
		double u = fc_rng_uniform(&a);
		assert_true(u >= 0 && u < 1);
		double v = fc_rng_uniform_pos(&a);
		assert_true(v > 0 && v < 1);
		assert_true(fc_rng_below(&a, 7) < 7);
	}
}

static void test_files(void **state)
{
	(void)state;
	const char *dir = fc_test_dir("core");
	char path[600], sub[600];
	snprintf(path, sizeof path, "%s/out.txt", dir);
	fc_file f;
	FC_ASSERT_OK(fc_file_open(&f, path, 0));
	fprintf(f.fp, "first\n");
	FC_ASSERT_OK(fc_file_commit(&f));
	/* an aborted rewrite leaves the earlier result in place */
	FC_ASSERT_OK(fc_file_open(&f, path, 0));
	fprintf(f.fp, "second\n");
	fc_file_abort(&f);
	char *data;
	size_t n;
	FC_ASSERT_OK(fc_file_read_all(path, &data, &n));
	assert_string_equal(data, "first\n");
	assert_int_equal(n, 6);
	fc_free(data);
	assert_false(fc_path_exists(f.tmp));
	uint64_t h1, h2;
	FC_ASSERT_OK(fc_hash_file(path, &h1));
	h2 = fc_hash_bytes(FC_HASH_INIT, "first\n", 6);
	assert_true(h1 == h2);
	snprintf(sub, sizeof sub, "%s/a/b/c", dir);
	FC_ASSERT_OK(fc_mkdir_p(sub));
	assert_true(fc_path_exists(sub));
	/* a tree goes whole; a link in it goes without what it points to */
	char leaf[700], link[700], top[600];
	snprintf(leaf, sizeof leaf, "%s/file.txt", sub);
	FC_ASSERT_OK(fc_file_open(&f, leaf, 0));
	FC_ASSERT_OK(fc_file_commit(&f));
	snprintf(link, sizeof link, "%s/a/b/to-out", dir);
	(void)unlink(link); /* left by an interrupted earlier run */
	assert_int_equal(symlink(path, link), 0);
	snprintf(top, sizeof top, "%s/a", dir);
	FC_ASSERT_OK(fc_remove_tree(top));
	assert_false(fc_path_exists(top));
	assert_true(fc_path_exists(path));
	FC_ASSERT_OK(fc_remove_tree(top)); /* already gone */
	FC_ASSERT_FAILS(fc_file_read_all("/nonexistent/x", &data, NULL),
	                FC_ERR_IO, "/nonexistent/x");
	FC_ASSERT_FAILS(fc_file_open(&f, "/nonexistent/dir/x", 0), FC_ERR_IO,
	                "cannot create");
}

static void test_numbers(void **state)
{
	(void)state;
	double v;
	long l;
	assert_int_equal(fc_parse_double(" 1.5e3 ", &v), 0);
	FC_ASSERT_CLOSE(v, 1500, 0, 0);
	assert_int_not_equal(fc_parse_double("1.5x", &v), 0);
	assert_int_not_equal(fc_parse_double("", &v), 0);
	assert_int_not_equal(fc_parse_double("nan", &v), 0);
	assert_int_equal(fc_parse_long("-12", &l), 0);
	assert_int_equal(l, -12);
	assert_int_not_equal(fc_parse_long("1.0", &l), 0);
	assert_true(fc_close(1.0, 1.0 + 1e-9, 1e-8, 0));
	assert_false(fc_close(1.0, 1.0 + 1e-9, 1e-12, 0));
	assert_false(fc_close(NAN, NAN, 1, 1));
}

static void test_ks(void **state)
{
	(void)state;
	double a[200], b[300], c[300];
	fc_rng g;
	fc_rng_init(&g, 1, 0);
	for (int i = 0; i < 200; i++)
		a[i] = fc_rng_normal(&g);
	for (int i = 0; i < 300; i++) {
		b[i] = fc_rng_normal(&g);
		c[i] = fc_rng_normal(&g) + 0.5;
	}
	double d, p;
	FC_ASSERT_OK(fc_ks_2samp(a, 200, a, 200, &d, &p));
	FC_ASSERT_CLOSE(d, 0, 0, 0);
	FC_ASSERT_CLOSE(p, 1, 0, 0);
	FC_ASSERT_OK(fc_ks_2samp(a, 200, b, 300, &d, &p));
	assert_true(p > 0.01);
	FC_ASSERT_OK(fc_ks_2samp(a, 200, c, 300, &d, &p));
	assert_true(p < 1e-4);
	/* D of two disjoint samples is 1 */
	double lo[3] = {1, 2, 3}, hi[2] = {10, 11};
	FC_ASSERT_OK(fc_ks_2samp(lo, 3, hi, 2, &d, &p));
	FC_ASSERT_CLOSE(d, 1, 0, 1e-15);
}

typedef struct sink_rec {
	int n, progress, final;
	char last[512];
} sink_rec;

static void rec_sink(void *user, fc_log_level lv, const char *msg, int final)
{
	sink_rec *r = user;
	r->n++;
	if (lv == FC_LOG_PROGRESS) {
		r->progress++;
		r->final += final;
	}
	snprintf(r->last, sizeof r->last, "%s", msg);
}

static void test_log_progress(void **state)
{
	(void)state;
	sink_rec r = {0};
	fc_log_set_sink(rec_sink, &r);
	fc_log(FC_LOG_INFO, "hello %d", 3);
	assert_string_equal(r.last, "hello 3");
	fc_log(FC_LOG_DEBUG, "hidden");
	assert_int_equal(r.n, 1);
	FC_WARN("careful");
	assert_non_null(strstr(r.last, "test_core.c:"));
	assert_non_null(strstr(r.last, ": warning: careful"));
	fc_progress p;
	fc_progress_begin(&p, "work", 10, "items");
	p.interval_s = 0;
	for (int i = 1; i <= 10; i++)
		fc_progress_update(&p, i, "x");
	fc_progress_end(&p, NULL);
	assert_true(r.progress >= 10);
	assert_int_equal(r.final, 1);
	assert_non_null(strstr(r.last, "work"));
	assert_non_null(strstr(r.last, "10/10"));
	fc_log_set_sink(NULL, NULL);
}

/* A quiet terminal (warnings only) still leaves the informational lines
 * in the log file; debug lines go to neither. */
static void test_log_file(void **state)
{
	(void)state;
	sink_rec r = {0};
	fc_log_set_sink(rec_sink, &r);
	FILE *fp = tmpfile();
	assert_non_null(fp);
	fc_log_level old = fc_log_get_level();
	fc_log_set_level(FC_LOG_WARN);
	fc_log_set_file(fp);
	fc_log(FC_LOG_INFO, "for the file");
	fc_log(FC_LOG_DEBUG, "for nobody");
	FC_WARN("for both");
	fc_log_set_file(NULL);
	fc_log_set_level(old);
	fc_log_set_sink(NULL, NULL);
	assert_int_equal(r.n, 1);
	assert_non_null(strstr(r.last, "for both"));
	char buf[1024] = {0};
	rewind(fp);
	size_t n = fread(buf, 1, sizeof buf - 1, fp);
	fclose(fp);
	assert_true(n > 0);
	assert_non_null(strstr(buf, "for the file\n"));
	assert_non_null(strstr(buf, ": warning: for both\n"));
	assert_null(strstr(buf, "for nobody"));
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_status_trace),
		cmocka_unit_test(test_alloc),
		cmocka_unit_test(test_philox_kat),
		cmocka_unit_test(test_rng_streams),
		cmocka_unit_test(test_files),
		cmocka_unit_test(test_numbers),
		cmocka_unit_test(test_ks),
		cmocka_unit_test(test_log_progress),
		cmocka_unit_test(test_log_file),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
