/*
 * STL reader, binary and ASCII.
 *
 * An STL file is a soup of triangles, each with its own three vertices. The
 * reader welds vertices whose positions are bit-for-bit identical (after
 * mapping -0 to +0) through an open-addressing hash table, so that the mesh
 * has shared vertices and its topology can be checked. Nearby but distinct
 * positions are left alone: that is fc_mesh_weld's job, with a tolerance
 * the caller chooses.
 *
 * Format detection. A binary file is 80 header bytes, a little-endian
 * uint32 count n and n records of 50 bytes, so its size is 84 + 50 n. Its
 * header may begin with "solid", like an ASCII file, so the first word
 * alone does not decide: a file that begins with "solid" and contains only
 * text bytes is parsed as ASCII; if that fails and the size matches a
 * binary file, it is parsed as binary instead. Everything else is binary.
 *
 * Untrusted input. Every read is bounds-checked against the buffer (which
 * need not be NUL-terminated), the declared count is compared with the
 * limit and with the size before anything is allocated, and every error
 * path frees what it allocated.
 */
#include "geom/geom_impl.h"

#include <ctype.h>
#include <limits.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

/* ---------------------------------------------------------------- vertex map */

/* Vertex index per slot, -1 when empty; load kept at most 1/2. */
typedef struct vmap {
	int32_t *slot;
	size_t mask;
	size_t n;
} vmap;

static uint64_t pos_hash(fc_vec3 p)
{
	uint64_t b[3];
	memcpy(&b[0], &p.x, 8);
	memcpy(&b[1], &p.y, 8);
	memcpy(&b[2], &p.z, 8);
	uint64_t h = b[0] * 0x9e3779b97f4a7c15ULL;
	h ^= b[1] * 0xc2b2ae3d27d4eb4fULL + (h >> 29);
	h ^= b[2] * 0x165667b19e3779f9ULL + (h >> 31);
	/* Final avalanche so that the low bits used as index mix well. */
	h ^= h >> 33;
	h *= 0xff51afd7ed558ccdULL;
	h ^= h >> 33;
	return h;
}

static fc_status vmap_alloc(vmap *h, size_t cap)
{
	h->slot = fc_malloc(cap, sizeof *h->slot);
	FC_CHECK(h->slot, FC_ERR_NOMEM,
	         "out of memory allocating a vertex table of %zu entries", cap);
	memset(h->slot, 0xff, cap * sizeof *h->slot);
	h->mask = cap - 1;
	return FC_OK;
}

static fc_status vmap_init(vmap *h, size_t expect)
{
	size_t cap = 64;
	while (cap < 2 * expect && cap < ((size_t)1 << 40))
		cap *= 2;
	h->n = 0;
	return vmap_alloc(h, cap);
}

static void vmap_free(vmap *h)
{
	fc_free(h->slot);
	h->slot = NULL;
}

static fc_status vmap_grow(vmap *h, const fc_mesh *m)
{
	vmap big;
	FC_TRY(vmap_alloc(&big, 2 * (h->mask + 1)));
	for (size_t i = 0; i <= h->mask; i++) {
		int32_t v = h->slot[i];
		if (v < 0)
			continue;
		size_t j = pos_hash(m->v[v]) & big.mask;
		while (big.slot[j] >= 0)
			j = (j + 1) & big.mask;
		big.slot[j] = v;
	}
	big.n = h->n;
	vmap_free(h);
	*h = big;
	return FC_OK;
}

/* The index of the vertex at p, added to m if it is new. */
static fc_status vmap_insert(vmap *h, fc_mesh *m, fc_vec3 p, int *idx)
{
	/* -0 and +0 are one position: adding +0 maps -0 to +0. */
	p = fc_v3(p.x + 0.0, p.y + 0.0, p.z + 0.0);
	if (2 * (h->n + 1) > h->mask + 1)
		FC_TRY(vmap_grow(h, m));
	size_t j = pos_hash(p) & h->mask;
	while (h->slot[j] >= 0) {
		if (memcmp(&m->v[h->slot[j]], &p, sizeof p) == 0) {
			*idx = h->slot[j];
			return FC_OK;
		}
		j = (j + 1) & h->mask;
	}
	FC_TRY(fc_mesh_add_vertex(m, p, idx));
	h->slot[j] = *idx;
	h->n++;
	return FC_OK;
}

/* ---------------------------------------------------------------- building */

typedef struct builder {
	fc_mesh *m;
	vmap h;
} builder;

static fc_status builder_init(builder *b, int nv, int nt)
{
	b->h.slot = NULL;
	FC_TRY(fc_mesh_create(nv, nt, &b->m));
	fc_status st = vmap_init(&b->h, (size_t)nv);
	if (st != FC_OK)
		fc_mesh_destroy(&b->m);
	FC_TRY(st);
	return FC_OK;
}

static void builder_free(builder *b)
{
	fc_mesh_destroy(&b->m);
	vmap_free(&b->h);
}

static fc_status builder_add(builder *b, const fc_vec3 p[3])
{
	int idx[3];
	for (int k = 0; k < 3; k++)
		FC_TRY(vmap_insert(&b->h, b->m, p[k], &idx[k]));
	/* A triangle whose corners weld together stays: the soup said so,
	 * and fc_mesh_check reports it as degenerate. */
	FC_TRY(fc_mesh_add_triangle(b->m, idx[0], idx[1], idx[2]));
	return FC_OK;
}

/* ---------------------------------------------------------------- binary */

static uint32_t le32(const unsigned char *p)
{
	return (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 |
	       (uint32_t)p[3] << 24;
}

static double le_float(const unsigned char *p)
{
	uint32_t u = le32(p);
	float f;
	memcpy(&f, &u, sizeof f);
	return (double)f;
}

/* `hint` ends the size messages: why a file was taken for binary. */
static fc_status read_binary(const unsigned char *d, size_t len,
                             const char *name, int max_tri, const char *hint,
                             fc_mesh **out)
{
	FC_CHECK(len >= 84, FC_ERR_PARSE,
	         "%s: truncated file: %zu bytes, but a binary STL needs 84 "
	         "for its header and triangle count%s",
	         name, len, hint);
	uint32_t n = le32(d + 80);
	/* Checked before any allocation: a forged count must not make us
	 * reserve gigabytes. */
	FC_CHECK(n <= (uint32_t)max_tri, FC_ERR_PARSE,
	         "%s: header declares %lu triangles, more than the limit of "
	         "%d%s",
	         name, (unsigned long)n, max_tri, hint);
	uint64_t need = 84 + 50 * (uint64_t)n;
	FC_CHECK(len >= need, FC_ERR_PARSE,
	         "%s: truncated file: triangle %llu is incomplete (header "
	         "declares %lu triangles, %llu bytes; the file has %zu "
	         "bytes)%s",
	         name, (unsigned long long)((len - 84) / 50), (unsigned long)n,
	         (unsigned long long)need, len, hint);
	FC_CHECK(len == need, FC_ERR_PARSE,
	         "%s: triangle count %lu in the header disagrees with the file "
	         "size (%zu bytes, expected %llu; room for %llu triangles)%s",
	         name, (unsigned long)n, len, (unsigned long long)need,
	         (unsigned long long)((len - 84) / 50), hint);
	FC_CHECK(n > 0, FC_ERR_PARSE, "%s: no triangles (empty binary STL)",
	         name);

	builder b;
	/* A closed mesh has about half as many vertices as triangles. */
	FC_TRY(builder_init(&b, (int)(n / 2 + 4), (int)n));
	fc_status st = FC_OK;
	for (uint32_t i = 0; i < n; i++) {
		/* Record: normal (ignored: recomputed from the winding),
		 * three vertices, 2 attribute bytes. */
		const unsigned char *r = d + 84 + 50 * (size_t)i + 12;
		fc_vec3 p[3];
		for (int k = 0; k < 3; k++) {
			p[k] = fc_v3(le_float(r + 12 * k), le_float(r + 12 * k + 4),
			             le_float(r + 12 * k + 8));
			FC_CHECK_GOTO(st,
			              isfinite(p[k].x) && isfinite(p[k].y) &&
			                      isfinite(p[k].z),
			              FC_ERR_PARSE, fail,
			              "%s: triangle %lu: vertex %d has a non-finite "
			              "coordinate (%g, %g, %g)",
			              name, (unsigned long)i, k, p[k].x, p[k].y,
			              p[k].z);
		}
		FC_TRY_GOTO(st, builder_add(&b, p), fail);
	}
	vmap_free(&b.h);
	*out = b.m;
	return FC_OK;
fail:
	builder_free(&b);
	return st;
}

/* ---------------------------------------------------------------- ASCII */

typedef struct lexer {
	const char *p, *end;
	long line;       /* line of the next character */
	const char *name;
	const char *tok; /* current token */
	size_t tlen;
	long tline;      /* line of the current token */
} lexer;

static int is_space(char c)
{
	return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\v' ||
	       c == '\f';
}

/* Advance to the next token; 0 at the end of the input. */
static int lex_next(lexer *lx)
{
	while (lx->p < lx->end && is_space(*lx->p)) {
		if (*lx->p == '\n')
			lx->line++;
		lx->p++;
	}
	if (lx->p >= lx->end)
		return 0;
	lx->tok = lx->p;
	lx->tline = lx->line;
	while (lx->p < lx->end && !is_space(*lx->p))
		lx->p++;
	lx->tlen = (size_t)(lx->p - lx->tok);
	return 1;
}

static int tok_is(const lexer *lx, const char *kw)
{
	size_t n = strlen(kw);
	if (lx->tlen != n)
		return 0;
	/* Case-insensitive: some exporters write FACET NORMAL. */
	for (size_t i = 0; i < n; i++)
		if (tolower((unsigned char)lx->tok[i]) != kw[i])
			return 0;
	return 1;
}

/*
 * Skip a solid's name: the rest of the line, but stop before `stop` on the
 * same line, so that a whole file written on one line still parses.
 */
static void lex_skip_name(lexer *lx, const char *stop)
{
	long line = lx->tline;
	for (;;) {
		lexer save = *lx;
		if (!lex_next(lx))
			return;
		if (lx->tline != line || tok_is(lx, stop)) {
			*lx = save; /* not part of the name: read it again */
			return;
		}
	}
}

/* A printable copy of the current token for messages. */
static const char *tok_show(const lexer *lx, char *buf, size_t n)
{
	size_t k = lx->tlen < n - 4 ? lx->tlen : n - 4;
	for (size_t i = 0; i < k; i++) {
		unsigned char c = (unsigned char)lx->tok[i];
		buf[i] = (c >= 0x20 && c < 0x7f) ? (char)c : '?';
	}
	if (k < lx->tlen) {
		memcpy(buf + k, "...", 3);
		k += 3;
	}
	buf[k] = '\0';
	return buf;
}

/* Read the keyword `kw` or fail naming the line. */
static fc_status expect(lexer *lx, const char *kw)
{
	char show[48];
	FC_CHECK(lex_next(lx), FC_ERR_PARSE,
	         "%s: line %ld: unexpected end of file (truncated?): expected "
	         "'%s'",
	         lx->name, lx->line, kw);
	FC_CHECK(tok_is(lx, kw), FC_ERR_PARSE,
	         "%s: line %ld: expected '%s', found '%s'", lx->name, lx->tline,
	         kw, tok_show(lx, show, sizeof show));
	return FC_OK;
}

/* Read a number; `finite` demands a finite value (vertices, not normals). */
static fc_status expect_number(lexer *lx, int finite, double *v)
{
	char buf[72], show[48];
	FC_CHECK(lex_next(lx), FC_ERR_PARSE,
	         "%s: line %ld: unexpected end of file (truncated?): expected "
	         "a number",
	         lx->name, lx->line);
	FC_CHECK(lx->tlen < sizeof buf, FC_ERR_PARSE,
	         "%s: line %ld: malformed number '%s'", lx->name, lx->tline,
	         tok_show(lx, show, sizeof show));
	memcpy(buf, lx->tok, lx->tlen);
	buf[lx->tlen] = '\0';
	char *e;
	double x = strtod(buf, &e);
	FC_CHECK(e == buf + lx->tlen, FC_ERR_PARSE,
	         "%s: line %ld: malformed number '%s'", lx->name, lx->tline,
	         tok_show(lx, show, sizeof show));
	FC_CHECK(!finite || isfinite(x), FC_ERR_PARSE,
	         "%s: line %ld: non-finite coordinate '%s'", lx->name,
	         lx->tline, tok_show(lx, show, sizeof show));
	*v = x;
	return FC_OK;
}

static fc_status parse_facet(lexer *lx, fc_vec3 p[3])
{
	double x[3];
	FC_TRY(expect(lx, "normal"));
	for (int k = 0; k < 3; k++)
		FC_TRY(expect_number(lx, 0, &x[k]));
	FC_TRY(expect(lx, "outer"));
	FC_TRY(expect(lx, "loop"));
	for (int i = 0; i < 3; i++) {
		FC_TRY(expect(lx, "vertex"));
		for (int k = 0; k < 3; k++)
			FC_TRY(expect_number(lx, 1, &x[k]));
		p[i] = fc_v3(x[0], x[1], x[2]);
	}
	FC_TRY(expect(lx, "endloop"));
	FC_TRY(expect(lx, "endfacet"));
	return FC_OK;
}

/*
 * solid NAME { facet normal n n n outer loop (vertex x y z){3} endloop
 * endfacet } endsolid NAME, possibly several solids in one file; tokens may
 * be spread over lines freely. A NAME is the rest of its line, up to a
 * 'facet' (or 'solid' after endsolid) on the same line.
 */
static fc_status parse_ascii(lexer *lx, builder *b, int max_tri)
{
	char show[48];
	FC_TRY(expect(lx, "solid"));
	lex_skip_name(lx, "facet");
	for (;;) {
		FC_CHECK(lex_next(lx), FC_ERR_PARSE,
		         "%s: line %ld: unexpected end of file (truncated?): "
		         "expected 'facet' or 'endsolid'",
		         lx->name, lx->line);
		if (tok_is(lx, "endsolid")) {
			lex_skip_name(lx, "solid");
			if (!lex_next(lx))
				break;
			FC_CHECK(tok_is(lx, "solid"), FC_ERR_PARSE,
			         "%s: line %ld: expected 'solid' or the end of "
			         "the file after 'endsolid', found '%s'",
			         lx->name, lx->tline,
			         tok_show(lx, show, sizeof show));
			lex_skip_name(lx, "facet");
			continue;
		}
		FC_CHECK(tok_is(lx, "facet"), FC_ERR_PARSE,
		         "%s: line %ld: expected 'facet' or 'endsolid', found "
		         "'%s'",
		         lx->name, lx->tline, tok_show(lx, show, sizeof show));
		long line = lx->tline;
		FC_CHECK(b->m->nt < max_tri, FC_ERR_PARSE,
		         "%s: line %ld: more than %d triangles (the limit)",
		         lx->name, line, max_tri);
		fc_vec3 p[3];
		FC_TRY(parse_facet(lx, p));
		FC_TRY(builder_add(b, p));
	}
	FC_CHECK(b->m->nt > 0, FC_ERR_PARSE, "%s: line %ld: no triangles",
	         lx->name, lx->line);
	return FC_OK;
}

static fc_status read_ascii(const char *d, size_t len, const char *name,
                            int max_tri, fc_mesh **out)
{
	lexer lx = {d, d + len, 1, name, d, 0, 1};
	/* Skip a UTF-8 byte-order mark, which some editors add. */
	if (len >= 3 && memcmp(d, "\xef\xbb\xbf", 3) == 0)
		lx.p += 3;
	builder b;
	/* Roughly 250 bytes per facet: a starting size, not a promise. */
	size_t guess = len / 250 + 4;
	if (guess > (size_t)max_tri)
		guess = (size_t)max_tri;
	FC_TRY(builder_init(&b, (int)(guess / 2 + 4), (int)guess));
	fc_status st;
	FC_TRY_GOTO(st, parse_ascii(&lx, &b, max_tri), fail);
	vmap_free(&b.h);
	*out = b.m;
	return FC_OK;
fail:
	builder_free(&b);
	return st;
}

/* ---------------------------------------------------------------- detection */

/* Only text bytes (and UTF-8 high bytes): no NUL or other controls. */
static int is_text(const unsigned char *d, size_t len)
{
	for (size_t i = 0; i < len; i++) {
		unsigned char c = d[i];
		if ((c < 0x20 && !(c >= 0x09 && c <= 0x0d)) || c == 0x7f)
			return 0;
	}
	return 1;
}

/* The first word is "solid" (in any case), after blanks and a BOM. */
static int starts_solid(const unsigned char *d, size_t len)
{
	size_t i = 0;
	if (len >= 3 && memcmp(d, "\xef\xbb\xbf", 3) == 0)
		i = 3;
	while (i < len && is_space((char)d[i]))
		i++;
	if (len - i < 5)
		return 0;
	for (int k = 0; k < 5; k++)
		if (tolower(d[i + (size_t)k]) != "solid"[k])
			return 0;
	return len - i == 5 || is_space((char)d[i + 5]);
}

fc_status fc_stl_read_buffer(const void *data, size_t len, const char *name,
                             int max_tri, fc_mesh **out)
{
	FC_CHECK(out, FC_ERR_ARG, "fc_stl_read_buffer: out is NULL");
	*out = NULL;
	if (!name)
		name = "<buffer>";
	FC_CHECK(data || len == 0, FC_ERR_ARG, "%s: data is NULL", name);
	FC_CHECK(max_tri >= 0, FC_ERR_ARG, "%s: negative triangle limit %d",
	         name, max_tri);
	if (max_tri == 0)
		max_tri = FC_STL_MAX_TRI_DEFAULT;
	const unsigned char *d = data;
	size_t nonblank = 0;
	for (size_t i = 0; i < len && !nonblank; i++)
		nonblank = !is_space((char)d[i]);
	FC_CHECK(nonblank, FC_ERR_PARSE, "%s: empty file", name);

	int size_ok = len >= 84 && 84 + 50 * (uint64_t)le32(d + 80) == len;
	int text = is_text(d, len), solid = starts_solid(d, len);
	if (text && solid) {
		fc_status st = read_ascii(data, len, name, max_tri, out);
		if (st == FC_OK)
			return FC_OK;
		/* A binary file whose header says "solid" and whose data
		 * happen to be text bytes: rare, but the size decides. */
		if (!size_ok || st == FC_ERR_NOMEM) {
			fc_error_push(st, __FILE__, __LINE__, __func__);
			return st;
		}
		fc_error_clear();
	} else if (text && !size_ok) {
		return FC_FAIL(FC_ERR_PARSE,
		               "%s: line 1: not an STL file: an ASCII STL "
		               "begins with 'solid', and the size (%zu bytes) "
		               "does not fit a binary one",
		               name, len);
	}
	/* A truncated binary file whose header says "solid" is far more common
	 * than an ASCII file with control bytes: read it as binary, and say
	 * so in case it was the other. */
	FC_TRY(read_binary(d, len, name, max_tri,
	                   solid ? " (it begins with 'solid' but holds binary "
	                           "bytes, so it was read as a binary STL)"
	                         : "",
	                   out));
	return FC_OK;
}

fc_status fc_stl_read(const char *path, int max_tri, fc_mesh **out)
{
	FC_CHECK(path && out, FC_ERR_ARG, "fc_stl_read: NULL argument");
	*out = NULL;
	char *data;
	size_t len;
	FC_TRY(fc_file_read_all(path, &data, &len));
	fc_status st = fc_stl_read_buffer(data, len, path, max_tri, out);
	fc_free(data);
	FC_TRY(st);
	return FC_OK;
}
