/* core: the case-file parameter table. */
#include "fc_test.h"

#include <string.h>

static void test_defaults_pass_checks(void **state)
{
	(void)state;
	fc_params p;
	fc_params_default(&p);
	assert_string_equal(p.shape.model, "braeburn");
	assert_int_equal(p.shape.count, 120);
	/* every default satisfies its own range and type */
	for (int i = 0; i < fc_params_count(); i++) {
		const fc_param_info *in = fc_params_info(i);
		fc_params q;
		fc_params_default(&q);
		FC_ASSERT_OK(fc_params_set_value(&q, in->section, in->key, in->def,
		                                 "", 2));
		assert_non_null(in->help);
		assert_true(strlen(in->help) > 5);
	}
	assert_null(fc_params_info(fc_params_count()));
}

static void test_load_and_errors(void **state)
{
	(void)state;
	fc_params p;
	fc_params_default(&p);
	FC_ASSERT_OK(fc_params_load_string(&p,
	                                   "# comment\n[shape]\ncount = 55\n"
	                                   "seed=7 ; inline comment\n",
	                                   "a.ini"));
	assert_int_equal(p.shape.count, 55);
	assert_int_equal(p.shape.seed, 7);

	fc_params_default(&p);
	FC_ASSERT_FAILS(fc_params_load_string(&p, "[shape]\n\ncolour = red\n",
	                                      "b.ini"),
	                FC_ERR_ARG, "b.ini:3: unknown key 'colour'");
	FC_ASSERT_FAILS(fc_params_load_string(&p, "[nope]\nx = 1\n", "c.ini"),
	                FC_ERR_ARG, "c.ini:2: unknown section [nope]");
	FC_ASSERT_FAILS(fc_params_load_string(&p, "[shape]\ncount = 0\n",
	                                      "d.ini"),
	                FC_ERR_ARG, "d.ini:2: shape.count = 0 is out of range");
	FC_ASSERT_FAILS(fc_params_load_string(&p, "[shape]\ncount = many\n",
	                                      "e.ini"),
	                FC_ERR_PARSE, "e.ini:2: shape.count: 'many' is not an "
	                              "integer");
	FC_ASSERT_FAILS(fc_params_load_string(&p, "[shape]\nthis is junk\n",
	                                      "f.ini"),
	                FC_ERR_PARSE, "f.ini:2: malformed line");
	FC_ASSERT_FAILS(fc_params_load_string(&p, "count = 3\n", "g.ini"),
	                FC_ERR_PARSE, "g.ini:1: key 'count' outside");
	FC_ASSERT_FAILS(fc_params_load(&p, "/nonexistent.ini"), FC_ERR_IO,
	                "/nonexistent.ini");
}

static void test_set(void **state)
{
	(void)state;
	fc_params p;
	fc_params_default(&p);
	FC_ASSERT_OK(fc_params_set(&p, "shape.count=12"));
	assert_int_equal(p.shape.count, 12);
	FC_ASSERT_OK(fc_params_set(&p, "shape.model=/tmp/x.shm"));
	assert_string_equal(p.shape.model, "/tmp/x.shm");
	FC_ASSERT_FAILS(fc_params_set(&p, "shape.count"), FC_ERR_ARG,
	                "expected section.key=value");
	FC_ASSERT_FAILS(fc_params_set(&p, "shape.cont=3"), FC_ERR_ARG,
	                "--set shape.cont=3: unknown key 'cont'");
	FC_ASSERT_FAILS(fc_params_set(&p, "shape.resolution=9"), FC_ERR_ARG,
	                "out of range");
}

static void test_write_roundtrip_and_hash(void **state)
{
	(void)state;
	fc_params p, q;
	fc_params_default(&p);
	FC_ASSERT_OK(fc_params_set(&p, "shape.count=77"));
	FC_ASSERT_OK(fc_params_set(&p, "run.name=a study"));
	const char *dir = fc_test_dir("params");
	char path[600];
	snprintf(path, sizeof path, "%s/used.ini", dir);
	FILE *f = fopen(path, "w");
	assert_non_null(f);
	FC_ASSERT_OK(fc_params_write(&p, f, NULL));
	fclose(f);
	fc_params_default(&q);
	FC_ASSERT_OK(fc_params_load(&q, path));
	assert_int_equal(q.shape.count, 77);
	assert_string_equal(q.run.name, "a study");
	assert_true(fc_params_hash(&p, NULL) == fc_params_hash(&q, NULL));
	assert_true(fc_params_hash(&p, "shape") == fc_params_hash(&q, "shape"));
	FC_ASSERT_OK(fc_params_set(&q, "shape.seed=99"));
	assert_true(fc_params_hash(&p, "shape") != fc_params_hash(&q, "shape"));
	assert_true(fc_params_hash(&p, "run") == fc_params_hash(&q, "run"));
	/* a skipped key is left out, the others still count */
	assert_true(fc_params_hash_skip(&p, "ib", NULL) ==
	            fc_params_hash(&p, "ib"));
	fc_params_default(&q);
	uint64_t h0 = fc_params_hash_skip(&q, "ib", "ib.scalar_wall");
	assert_true(h0 != fc_params_hash(&q, "ib"));
	FC_ASSERT_OK(fc_params_set(&q, "ib.scalar_wall=node"));
	assert_true(fc_params_hash_skip(&q, "ib", "shape.seed,ib.scalar_wall") ==
	            h0);
	assert_true(fc_params_hash(&q, "ib") != fc_params_hash(&p, "ib"));
	FC_ASSERT_OK(fc_params_set(&q, "ib.theta_min=0.1"));
	assert_true(fc_params_hash_skip(&q, "ib", "ib.scalar_wall") != h0);
}

static void test_help(void **state)
{
	(void)state;
	const char *dir = fc_test_dir("params");
	char path[600];
	snprintf(path, sizeof path, "%s/help.md", dir);
	FILE *f = fopen(path, "w");
	assert_non_null(f);
	fc_params_help(f, 1);
	fclose(f);
	char *s;
	FC_ASSERT_OK(fc_file_read_all(path, &s, NULL));
	assert_non_null(strstr(s, "| `shape.count` | int | `120` |"));
	fc_free(s);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_defaults_pass_checks),
		cmocka_unit_test(test_load_and_errors),
		cmocka_unit_test(test_set),
		cmocka_unit_test(test_write_roundtrip_and_hash),
		cmocka_unit_test(test_help),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
