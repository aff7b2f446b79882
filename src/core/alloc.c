/* Checked allocation with a fail-the-N-th hook for tests (as Lua's). */
#include "fruitcool/core.h"

#include <stdatomic.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

static atomic_long fail_countdown;

void fc_alloc_fail_after(long n) { atomic_store(&fail_countdown, n); }

static int should_fail(void)
{
	long c = atomic_load(&fail_countdown);
	if (c <= 0)
		return 0;
	c = atomic_fetch_sub(&fail_countdown, 1);
	return c == 1;
}

void *fc_malloc(size_t n, size_t size)
{
	if (size && n > SIZE_MAX / size)
		return NULL;
	if (n == 0 || size == 0)
		n = size = 1; /* a valid unique pointer, as malloc(1) */
	if (should_fail())
		return NULL;
	return malloc(n * size);
}

void *fc_calloc(size_t n, size_t size)
{
	if (size && n > SIZE_MAX / size)
		return NULL;
	if (n == 0 || size == 0)
		n = size = 1;
	if (should_fail())
		return NULL;
	return calloc(n, size);
}

void *fc_realloc(void *p, size_t n, size_t size)
{
	if (size && n > SIZE_MAX / size)
		return NULL;
	if (n == 0 || size == 0)
		n = size = 1;
	if (should_fail())
		return NULL;
	return realloc(p, n * size);
}

void fc_free(void *p) { free(p); }

char *fc_strdup(const char *s)
{
	size_t n = strlen(s) + 1;
	char *d = fc_malloc(n, 1);
	if (d)
		memcpy(d, s, n);
	return d;
}
