/* STL read and write, OBJ and PLY write, and the rejection of bad files. */
#include "geom_fixtures.h"

#include <stdlib.h>
#include <unistd.h>

static const char *dir(void) { return fc_test_dir("geom_stl"); }

static const char *path_of(const char *name)
{
	static char p[1024];
	snprintf(p, sizeof p, "%s/%s", dir(), name);
	return p;
}

/* A tetrahedron in ASCII STL, one line per entry, 30 lines. */
static const char *tet_lines[30] = {
	"solid tet",
	"facet normal 0 0 -1", " outer loop", "  vertex 0 0 0",
	"  vertex 0 1 0", "  vertex 1 0 0", " endloop", "endfacet",
	"facet normal 0 -1 0", " outer loop", "  vertex 0 0 0",
	"  vertex 1 0 0", "  vertex 0 0 1", " endloop", "endfacet",
	"facet normal -1 0 0", " outer loop", "  vertex 0 0 0",
	"  vertex 0 0 1", "  vertex 0 1 0", " endloop", "endfacet",
	"facet normal 1 1 1", " outer loop", "  vertex 1 0 0",
	"  vertex 0 1 0", "  vertex 0 0 1", " endloop", "endfacet",
	"endsolid tet",
};

/* The tetrahedron's text with line `line` (1-based; 0: none) replaced,
 * and only the first `nlines` lines. */
static const char *tet_text(int line, const char *repl, int nlines)
{
	static char buf[4096];
	size_t n = 0;
	for (int i = 0; i < nlines; i++)
		n += (size_t)snprintf(buf + n, sizeof buf - n, "%s\n",
		                      i + 1 == line ? repl : tet_lines[i]);
	return buf;
}

static fc_mesh *read_ok(const char *text)
{
	fc_mesh *m;
	FC_ASSERT_OK(fc_stl_read_buffer(text, strlen(text), "t.stl", 0, &m));
	return m;
}

/* The bytes of a file (caller frees). */
static char *slurp(const char *path, size_t *len)
{
	char *d[1] = {NULL};
	FC_ASSERT_OK(fc_file_read_all(path, &d[0], len));
	return d[0];
}

static void put_u32(unsigned char *p, uint32_t u)
{
	for (int i = 0; i < 4; i++)
		p[i] = (unsigned char)(u >> (8 * i));
}

/* Every triangle has the same corner positions in both meshes. */
static void assert_same_triangles(const fc_mesh *a, const fc_mesh *b,
                                  double tol)
{
	assert_int_equal(a->nt, b->nt);
	for (int i = 0; i < a->nt; i++)
		for (int k = 0; k < 3; k++) {
			fc_vec3 p = a->v[a->t[3 * i + k]], q = b->v[b->t[3 * i + k]];
			FC_ASSERT_CLOSE(p.x, q.x, tol, 0);
			FC_ASSERT_CLOSE(p.y, q.y, tol, 0);
			FC_ASSERT_CLOSE(p.z, q.z, tol, 0);
		}
}

static void test_binary_round_trip(void **state)
{
	(void)state;
	fc_mesh *s = fx_sphere(6, 0.04), *r;
	const char *p = path_of("sphere.stl");
	FC_ASSERT_OK(fc_stl_write(s, p, "a sphere"));
	size_t len;
	char *d = slurp(p, &len);
	assert_int_equal(len, 84 + 50 * (size_t)s->nt);
	assert_memory_equal(d, "a sphere", 8);
	fc_free(d);
	FC_ASSERT_OK(fc_stl_read(p, 0, &r));
	/* Single precision, but the welded topology is exactly back. */
	assert_int_equal(r->nv, s->nv);
	assert_same_triangles(s, r, 1e-7);
	FC_ASSERT_OK(fc_mesh_require_closed(r, p));
	fc_mass_props a, b;
	FC_ASSERT_OK(fc_mesh_mass_props(s, &a));
	FC_ASSERT_OK(fc_mesh_mass_props(r, &b));
	FC_ASSERT_CLOSE(b.volume, a.volume, 1e-6, 0);
	fc_mesh_destroy(&r);
	/* A binary header that begins with "solid" is still binary. */
	FC_ASSERT_OK(fc_stl_write(s, p, "solid but binary"));
	FC_ASSERT_OK(fc_stl_read(p, 0, &r));
	assert_int_equal(r->nt, s->nt);
	fc_mesh_destroy(&r);
	fc_mesh_destroy(&s);
}

static void test_ascii_round_trip(void **state)
{
	(void)state;
	fc_mesh *s = fx_sphere(5, 1.7), *r;
	fc_mesh_transform(s, 1.0, fc_quat_from_axis_angle(fc_v3(1, 2, 3), 0.4),
	                  fc_v3(0.1, 1e3, -7));
	const char *p = path_of("sphere_ascii.stl");
	FC_ASSERT_OK(fc_stl_write_ascii(s, p, "name\nwith newline"));
	FC_ASSERT_OK(fc_stl_read(p, 0, &r));
	/* 17 digits: exactly the same doubles. */
	assert_int_equal(r->nv, s->nv);
	assert_same_triangles(s, r, 0);
	FC_ASSERT_OK(fc_mesh_require_closed(r, p));
	fc_mesh_destroy(&r);
	fc_mesh_destroy(&s);

	/* Variants seen in the wild: upper case, CRLF, no final newline,
	 * NaN normals, two solids, a byte-order mark. */
	fc_mesh *m = read_ok(tet_text(0, NULL, 30));
	assert_int_equal(m->nv, 4);
	assert_int_equal(m->nt, 4);
	FC_ASSERT_OK(fc_mesh_require_closed(m, "tet"));
	fc_mesh_destroy(&m);
	m = read_ok("\xef\xbb\xbfSOLID x\r\nFACET NORMAL nan nan nan\r\n"
	            "OUTER LOOP\r\nVERTEX 0 0 0\r\nVERTEX 1 0 0\r\n"
	            "VERTEX 0 1 0\r\nENDLOOP\r\nENDFACET\r\nENDSOLID x\r\n"
	            "solid y\nfacet normal 0 0 1 outer loop vertex 0 0 0 vertex "
	            "-1 0 0 vertex 0 -1 0 endloop endfacet endsolid");
	assert_int_equal(m->nt, 2);
	assert_int_equal(m->nv, 5);
	fc_mesh_destroy(&m);
	/* A whole file on one line: the name stops at 'facet'. */
	m = read_ok("solid one line facet normal 0 0 1 outer loop vertex 0 0 0 "
	            "vertex 1 0 0 vertex 0 1 0 endloop endfacet endsolid one "
	            "line solid two facet normal 0 0 1 outer loop vertex 0 0 1 "
	            "vertex 1 0 1 vertex 0 1 1 endloop endfacet endsolid");
	assert_int_equal(m->nt, 2);
	fc_mesh_destroy(&m);
}

static void test_other_writers(void **state)
{
	(void)state;
	fc_mesh *m = fx_unit_box();
	/* A degenerate triangle is written as it is. */
	FC_ASSERT_OK(fc_mesh_add_triangle(m, 0, 1, 1));
	const char *p = path_of("box.obj");
	FC_ASSERT_OK(fc_obj_write(m, p));
	size_t len;
	char *d = slurp(p, &len);
	assert_non_null(strstr(d, "\nv 1 1 1\n"));
	assert_non_null(strstr(d, "\nf 1 3 4\n"));
	assert_non_null(strstr(d, "\nf 1 2 2\n"));
	fc_free(d);

	p = path_of("box.ply");
	FC_ASSERT_OK(fc_ply_write(m, p));
	char *ply = slurp(p, &len);
	const char *end = strstr(ply, "end_header\n");
	assert_non_null(end);
	assert_non_null(strstr(ply, "element vertex 8\n"));
	assert_non_null(strstr(ply, "element face 13\n"));
	size_t head = (size_t)(end - ply) + strlen("end_header\n");
	assert_int_equal(len, head + 24 * 8 + 13 * 13);
	/* Vertex 7 = (1, 1, 1) as little-endian doubles. */
	double x;
	unsigned char *v7 = (unsigned char *)ply + head + 24 * 7;
	uint64_t u = 0;
	for (int i = 7; i >= 0; i--)
		u = u << 8 | v7[i];
	memcpy(&x, &u, sizeof x);
	FC_ASSERT_CLOSE(x, 1.0, 0, 0);
	assert_int_equal((unsigned char)ply[head + 24 * 8], 3);
	fc_free(ply);

	p = path_of("degenerate.stl");
	FC_ASSERT_OK(fc_stl_write(m, p, NULL));
	fc_mesh *r;
	FC_ASSERT_OK(fc_stl_read(p, 0, &r));
	fc_mesh_topology t;
	FC_ASSERT_OK(fc_mesh_check(r, &t));
	assert_int_equal(t.degenerate_triangles, 1);
	fc_mesh_destroy(&r);
	fc_mesh_destroy(&m);
}

/* A failed write leaves the earlier file and no temporary behind. */
static void test_write_failures(void **state)
{
	(void)state;
	fc_mesh *m = fx_unit_box();
	const char *p = path_of("keep.stl");
	FC_ASSERT_OK(fc_stl_write(m, p, "first"));
	m->v[3].x = 1e39; /* beyond single precision */
	FC_ASSERT_FAILS(fc_stl_write(m, p, "second"), FC_ERR_ARG,
	                "single precision");
	size_t len;
	char *d = slurp(p, &len);
	assert_memory_equal(d, "first", 5);
	assert_int_equal(len, 84 + 50 * 12);
	fc_free(d);
	char tmp[1100];
	snprintf(tmp, sizeof tmp, "%s.tmp.%ld", p, (long)getpid());
	assert_false(fc_path_exists(tmp));
	m->v[3].x = (double)NAN;
	FC_ASSERT_FAILS(fc_stl_write_ascii(m, p, "x"), FC_ERR_ARG, "non-finite");
	FC_ASSERT_FAILS(fc_obj_write(m, p), FC_ERR_ARG, "vertex 3");
	assert_false(fc_path_exists(tmp));
	FC_ASSERT_FAILS(fc_stl_write(m, "/nonexistent-dir/x.stl", NULL),
	                FC_ERR_IO, "nonexistent-dir");
	FC_ASSERT_FAILS(fc_ply_write(m, "/nonexistent-dir/x.ply"), FC_ERR_IO,
	                "x.ply");
	fc_mesh *r = m;
	FC_ASSERT_FAILS(fc_stl_read("/nonexistent-dir/x.stl", 0, &r), FC_ERR_IO,
	                "x.stl");
	assert_null(r);
	fc_mesh_destroy(&m);
}

/* Each malformed binary file: FC_ERR_PARSE naming file and triangle. */
static void test_bad_binary(void **state)
{
	(void)state;
	fc_mesh *m = fx_unit_box(), *r;
	const char *p = path_of("good.stl");
	FC_ASSERT_OK(fc_stl_write(m, p, NULL));
	fc_mesh_destroy(&m);
	size_t len;
	char *good = slurp(p, &len);
	unsigned char *buf = malloc(len + 100);
	assert_non_null(buf);

	p = fx_write_file(dir(), "empty.stl", "", 0);
	FC_ASSERT_FAILS(fc_stl_read(p, 0, &r), FC_ERR_PARSE, "empty.stl: empty");
	assert_null(r);

	/* Truncated in triangle 11. */
	p = fx_write_file(dir(), "trunc.stl", good, len - 10);
	FC_ASSERT_FAILS(fc_stl_read(p, 0, &r), FC_ERR_PARSE, "trunc.stl");
	assert_non_null(strstr(fc_error_message(), "truncated"));
	assert_non_null(strstr(fc_error_message(), "triangle 11"));
	p = fx_write_file(dir(), "short.stl", good, 50);
	FC_ASSERT_FAILS(fc_stl_read(p, 0, &r), FC_ERR_PARSE,
	                "short.stl: truncated");

	/* The count says 12, the size has room for 13. */
	memcpy(buf, good, len);
	memset(buf + len, 0, 50);
	p = fx_write_file(dir(), "count.stl", buf, len + 50);
	FC_ASSERT_FAILS(fc_stl_read(p, 0, &r), FC_ERR_PARSE,
	                "count.stl: triangle count 12");

	/* Non-finite coordinates in triangle 5: NaN, then infinity. */
	const float bad[2] = {NAN, INFINITY};
	for (int i = 0; i < 2; i++) {
		memcpy(buf, good, len);
		unsigned char *f = buf + 84 + 50 * 5 + 12 + 12 + 4;
		uint32_t u;
		memcpy(&u, &bad[i], 4);
		put_u32(f, u);
		p = fx_write_file(dir(), "nan.stl", buf, len);
		FC_ASSERT_FAILS(fc_stl_read(p, 0, &r), FC_ERR_PARSE,
		                "nan.stl: triangle 5: vertex 1 has a non-finite");
	}

	/* A forged huge count is refused before anything is allocated: with
	 * every allocation failing, the answer is still PARSE, not NOMEM. */
	memcpy(buf, good, 84);
	put_u32(buf + 80, 0xffffffffu);
	fc_alloc_fail_after(1);
	fc_status st = fc_stl_read_buffer(buf, 84 + 50, "huge.stl", 0, &r);
	fc_alloc_fail_after(0);
	assert_int_equal(st, FC_ERR_PARSE);
	assert_non_null(strstr(fc_error_message(), "huge.stl"));
	assert_non_null(strstr(fc_error_message(), "4294967295 triangles"));
	/* Even a consistent size is refused above the caller's limit. */
	FC_ASSERT_FAILS(fc_stl_read_buffer(good, len, "box.stl", 5, &r),
	                FC_ERR_PARSE, "box.stl: header declares 12 triangles, "
	                              "more than the limit of 5");
	FC_ASSERT_FAILS(fc_stl_read_buffer(good, len, "box.stl", -1, &r),
	                FC_ERR_ARG, "limit");
	/* No triangles at all. */
	memcpy(buf, good, 84);
	put_u32(buf + 80, 0);
	FC_ASSERT_FAILS(fc_stl_read_buffer(buf, 84, "none.stl", 0, &r),
	                FC_ERR_PARSE, "none.stl: no triangles");
	/* The limit is inclusive. */
	FC_ASSERT_OK(fc_stl_read_buffer(good, len, "box.stl", 12, &r));
	fc_mesh_destroy(&r);
	free(buf);
	fc_free(good);
}

/* Each malformed ASCII file: FC_ERR_PARSE naming file and line. */
static void test_bad_ascii(void **state)
{
	(void)state;
	struct {
		int line;
		const char *repl;
		const char *needle;
	} cases[] = {
		{12, "  vertx 1 0 0", "bad.stl: line 12: expected 'vertex', "
		                      "found 'vertx'"},
		{19, "  vertex 0 0.0.1 1", "bad.stl: line 19: malformed number "
		                           "'0.0.1'"},
		{19, "  vertex 0 0 1e", "line 19: malformed number"},
		{26, "  vertex nan 1 0", "bad.stl: line 26: non-finite "
		                         "coordinate 'nan'"},
		{26, "  vertex 0 1e999 0", "line 26: non-finite coordinate"},
		{26, "  vertex 0 -inf 0", "line 26: non-finite coordinate"},
		{16, "facet normal 0 0", "line 17: malformed number 'outer'"},
		{8, "endfacett", "line 8: expected 'endfacet'"},
		{9, "facets normal 0 0 1", "line 9: expected 'facet' or "
		                           "'endsolid'"},
		{30, "endsolid tet\nrubbish", "line 31: expected 'solid' or the "
		                              "end of the file"},
		{4, "  vertex 0 0 0\x01", "so it was read as a binary STL"},
	};
	for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
		const char *txt = tet_text(cases[i].line, cases[i].repl, 30);
		const char *p = fx_write_file(dir(), "bad.stl", txt, strlen(txt));
		fc_mesh *r;
		FC_ASSERT_FAILS(fc_stl_read(p, 0, &r), FC_ERR_PARSE,
		                cases[i].needle);
		assert_non_null(strstr(fc_error_message(), "bad.stl: "));
		assert_null(r);
	}
	fc_mesh *r;
	/* Truncated: the file ends inside a facet, or before endsolid. */
	const char *txt = tet_text(0, NULL, 25);
	FC_ASSERT_FAILS(fc_stl_read_buffer(txt, strlen(txt), "cut.stl", 0, &r),
	                FC_ERR_PARSE, "cut.stl: line 26: unexpected end of file");
	txt = tet_text(0, NULL, 29);
	FC_ASSERT_FAILS(fc_stl_read_buffer(txt, strlen(txt), "cut.stl", 0, &r),
	                FC_ERR_PARSE, "expected 'facet' or 'endsolid'");
	/* Long garbage tokens are cut short in the message. */
	char longtok[300];
	memset(longtok, 'z', sizeof longtok - 1);
	longtok[sizeof longtok - 1] = '\0';
	txt = tet_text(2, longtok, 30);
	FC_ASSERT_FAILS(fc_stl_read_buffer(txt, strlen(txt), "long.stl", 0, &r),
	                FC_ERR_PARSE, "zzz...'");
	assert_true(strlen(fc_error_message()) < 200);
	txt = tet_text(4, "  vertex 0 0 0000000000000000000000000000000000000"
	                  "0000000000000000000000000000000000000000000", 30);
	FC_ASSERT_FAILS(fc_stl_read_buffer(txt, strlen(txt), "long.stl", 0, &r),
	                FC_ERR_PARSE, "line 4: malformed number");
	/* Not STL at all, no triangles, too many triangles. */
	FC_ASSERT_FAILS(fc_stl_read_buffer("v 1 2 3\nf 1 2 3\n", 16, "a.obj", 0,
	                                   &r),
	                FC_ERR_PARSE, "a.obj: line 1: not an STL file");
	FC_ASSERT_FAILS(fc_stl_read_buffer("solid\nendsolid\n", 15, "e.stl", 0,
	                                   &r),
	                FC_ERR_PARSE, "e.stl: line 3: no triangles");
	FC_ASSERT_FAILS(fc_stl_read_buffer("  \n\t\n", 5, "blank.stl", 0, &r),
	                FC_ERR_PARSE, "blank.stl: empty");
	txt = tet_text(0, NULL, 30);
	FC_ASSERT_FAILS(fc_stl_read_buffer(txt, strlen(txt), "t.stl", 3, &r),
	                FC_ERR_PARSE, "t.stl: line 23: more than 3 triangles");
	FC_ASSERT_FAILS(fc_stl_read_buffer(NULL, 0, "n.stl", 0, &r),
	                FC_ERR_PARSE, "n.stl: empty");
	/* Unnamed buffers get a name. */
	FC_ASSERT_FAILS(fc_stl_read_buffer("solid", 5, NULL, 0, &r),
	                FC_ERR_PARSE, "<buffer>: line 1");
}

/* Every allocation failing in turn: NOMEM or success, never a leak. */
static void test_read_alloc_failures(void **state)
{
	(void)state;
	fc_mesh *s = fx_sphere(3, 1.0);
	const char *pb = path_of("af.stl"), *pa = path_of("af_ascii.stl");
	FC_ASSERT_OK(fc_stl_write(s, pb, NULL));
	FC_ASSERT_OK(fc_stl_write_ascii(s, pa, NULL));
	fc_mesh_destroy(&s);
	const char *paths[2] = {pb, pa};
	for (int f = 0; f < 2; f++)
		for (long n = 1; n < 30; n++) {
			fc_mesh *r;
			fc_alloc_fail_after(n);
			fc_status st = fc_stl_read(paths[f], 0, &r);
			fc_alloc_fail_after(0);
			assert_true(st == FC_OK || st == FC_ERR_NOMEM);
			if (st != FC_OK)
				assert_null(r);
			fc_mesh_destroy(&r);
		}
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_binary_round_trip),
		cmocka_unit_test(test_ascii_round_trip),
		cmocka_unit_test(test_other_writers),
		cmocka_unit_test(test_write_failures),
		cmocka_unit_test(test_bad_binary),
		cmocka_unit_test(test_bad_ascii),
		cmocka_unit_test(test_read_alloc_failures),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
