/*
 * A driver for fuzz targets in builds without libFuzzer: run every file of
 * a corpus directory through LLVMFuzzerTestOneInput, then 20000 mutants of
 * them, generated deterministically from a fixed seed (the same inputs in
 * every run, so a failure here reproduces). The mutations aim at what
 * parsers get wrong: flipped bits, truncations, forged count fields, lines
 * of garbage inserted between good ones, odd numbers, deleted and repeated
 * ranges. Memory errors show up under the sanitizers; the program itself
 * exits 0 once every input has run.
 *
 * Usage: <target>_replay CORPUS_DIR [MUTATIONS]
 */
#include <dirent.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fruitcool/core.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

#define MAX_INPUT 16384
#define MAX_FILES 512

typedef struct input {
	unsigned char *d;
	size_t n;
} input;

/* Run one input from an allocation of exactly its size, so that the
 * sanitizers see a read one byte past the end. */
static void run_one(const unsigned char *d, size_t n)
{
	unsigned char *copy = malloc(n ? n : 1);
	if (!copy)
		return;
	if (n)
		memcpy(copy, d, n);
	LLVMFuzzerTestOneInput(copy, n);
	free(copy);
}

/* Lines to insert, with their lengths (one holds a NUL). */
#define LINE(s) {s, sizeof s - 1}
static const struct {
	const char *s;
	size_t n;
} garbage_lines[] = {
	LINE("vertex 1 2\n"),
	LINE("vertex 1 2 3 4\n"),
	LINE("facet normal\n"),
	LINE("facet normal 0 0 1\nouter loop\n"),
	LINE("endloop\nendfacet\n"),
	LINE("endsolid\n"),
	LINE("endsolid x\nsolid y\n"),
	LINE("solid\n"),
	LINE("vertex nan inf -inf\n"),
	LINE("vertex 1e999 -0 0x1p3\n"),
	LINE("vertex 1e-320 3.4e38 -3.4e38\n"),
	LINE("\r\n\r\n"),
	LINE("\t \v\f\n"),
	LINE("outer loop outer loop\n"),
	LINE("facet normal 0 0 1 outer loop vertex 0 0 0 vertex 1 0 0 "
	     "vertex 0 1 0 endloop endfacet\n"),
	LINE("\xef\xbb\xbf\n"),
	LINE("\x00\x01\x02\n"),
};
#undef LINE

static const char *const odd_numbers[] = {
	"0", "-0", "1e308", "1e309", "-1e-400", "nan", "inf", "0x1p-1074",
	"1.5.5", "+", "-", ".", "e5", "1e", "99999999999999999999999999",
};

/* Replace a random run of digits by an odd number. */
static size_t mutate_number(fc_rng *g, unsigned char *d, size_t n,
                            size_t cap)
{
	if (n == 0)
		return n;
	size_t i = (size_t)fc_rng_below(g, n);
	while (i < n && !(d[i] >= '0' && d[i] <= '9'))
		i++;
	if (i >= n)
		return n;
	size_t j = i;
	while (j < n && ((d[j] >= '0' && d[j] <= '9') || d[j] == '.' ||
	                 d[j] == 'e' || d[j] == '-'))
		j++;
	const char *s = odd_numbers[fc_rng_below(
		g, sizeof odd_numbers / sizeof odd_numbers[0])];
	size_t k = strlen(s);
	if (n - (j - i) + k > cap)
		return n;
	memmove(d + i + k, d + j, n - j);
	memcpy(d + i, s, k);
	return n - (j - i) + k;
}

static size_t mutate(fc_rng *g, unsigned char *d, size_t n, size_t cap)
{
	switch (fc_rng_below(g, 8)) {
	case 0: /* flip a bit */
		if (n)
			d[fc_rng_below(g, n)] ^= (unsigned char)(1u
			                                         << fc_rng_below(g, 8));
		return n;
	case 1: /* a random or a special byte */
		if (n) {
			static const unsigned char sp[] = {0, 0xff, '\n', ' ',
			                                   '-', '.', 'e', '9'};
			d[fc_rng_below(g, n)] =
				fc_rng_below(g, 2) ? (unsigned char)fc_rng_u32(g)
				                   : sp[fc_rng_below(g, sizeof sp)];
		}
		return n;
	case 2: /* truncate */
		return n ? (size_t)fc_rng_below(g, n) : 0;
	case 3: { /* forge the binary triangle count */
		if (n < 84)
			return n;
		uint32_t have = (uint32_t)((n - 84) / 50);
		const uint32_t v[] = {0,           1,          have - 1, have + 1,
		                      0xffffffffu, 0x7fffffffu, 50000001u,
		                      fc_rng_u32(g)};
		uint32_t c = v[fc_rng_below(g, sizeof v / sizeof v[0])];
		for (int k = 0; k < 4; k++)
			d[80 + k] = (unsigned char)(c >> (8 * k));
		return n;
	}
	case 4: { /* insert a garbage line after a newline */
		size_t gi = (size_t)fc_rng_below(
			g, sizeof garbage_lines / sizeof garbage_lines[0]);
		const char *s = garbage_lines[gi].s;
		size_t k = garbage_lines[gi].n;
		if (n + k > cap)
			return n;
		size_t at = n ? (size_t)fc_rng_below(g, n + 1) : 0;
		while (at < n && d[at] != '\n')
			at++;
		if (at < n)
			at++;
		memmove(d + at + k, d + at, n - at);
		memcpy(d + at, s, k);
		return n + k;
	}
	case 5: { /* delete a range */
		if (n == 0)
			return n;
		size_t a = (size_t)fc_rng_below(g, n);
		size_t len = (size_t)fc_rng_below(g, n - a) + 1;
		memmove(d + a, d + a + len, n - a - len);
		return n - len;
	}
	case 6: { /* repeat a range */
		if (n == 0)
			return n;
		size_t a = (size_t)fc_rng_below(g, n);
		size_t len = (size_t)fc_rng_below(g, n - a) + 1;
		if (n + len > cap)
			return n;
		memmove(d + a + len, d + a, n - a);
		return n + len;
	}
	default:
		return mutate_number(g, d, n, cap);
	}
}

int main(int argc, char **argv)
{
	if (argc < 2) {
		fprintf(stderr, "usage: %s CORPUS_DIR [MUTATIONS]\n", argv[0]);
		return 2;
	}
	long nmut = 20000;
	if (argc > 2 && (fc_parse_long(argv[2], &nmut) != 0 || nmut < 0)) {
		fprintf(stderr, "%s: bad mutation count '%s'\n", argv[0], argv[2]);
		return 2;
	}
	DIR *dir = opendir(argv[1]);
	if (!dir) {
		fprintf(stderr, "%s: cannot open corpus directory %s\n", argv[0],
		        argv[1]);
		return 1;
	}
	/* Sorted names: readdir's order differs between file systems, and
	 * the mutants must not. */
	char *names[MAX_FILES];
	int nf = 0;
	struct dirent *e;
	while ((e = readdir(dir)) && nf < MAX_FILES) {
		if (e->d_name[0] == '.')
			continue;
		names[nf] = fc_strdup(e->d_name);
		if (names[nf])
			nf++;
	}
	closedir(dir);
	for (int i = 1; i < nf; i++)
		for (int j = i; j > 0 && strcmp(names[j - 1], names[j]) > 0; j--) {
			char *t = names[j];
			names[j] = names[j - 1];
			names[j - 1] = t;
		}

	input in[MAX_FILES];
	int ni = 0;
	for (int i = 0; i < nf; i++) {
		char path[4096];
		char *data;
		size_t len;
		if (fc_path_join(path, sizeof path, argv[1], names[i]) == FC_OK &&
		    fc_file_read_all(path, &data, &len) == FC_OK) {
			if (len <= MAX_INPUT) {
				in[ni].d = (unsigned char *)data;
				in[ni].n = len;
				ni++;
				run_one(in[ni - 1].d, len);
			} else {
				fc_free(data);
			}
		}
		fc_free(names[i]);
	}
	if (ni == 0) {
		fprintf(stderr, "%s: no inputs in %s\n", argv[0], argv[1]);
		return 1;
	}

	fc_rng g;
	fc_rng_init(&g, 0x5eed, 0);
	const size_t cap = 2 * MAX_INPUT;
	unsigned char *buf = malloc(cap);
	if (!buf)
		return 1;
	for (long k = 0; k < nmut; k++) {
		const input *src = &in[fc_rng_below(&g, (uint64_t)ni)];
		memcpy(buf, src->d, src->n);
		size_t n = src->n;
		int rounds = 1 + (int)fc_rng_below(&g, 4);
		for (int r = 0; r < rounds; r++)
			n = mutate(&g, buf, n, cap);
		run_one(buf, n);
	}
	free(buf);
	for (int i = 0; i < ni; i++)
		fc_free(in[i].d);
	printf("%s: %d corpus inputs and %ld mutants ran\n", argv[0], ni, nmut);
	return 0;
}
