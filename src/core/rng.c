/* Philox-4x32-10 counter-based random numbers (Salmon et al. 2011). */
#include "fruitcool/core.h"

#include <math.h>

#define PHILOX_M0 0xD2511F53u
#define PHILOX_M1 0xCD9E8D57u
#define PHILOX_W0 0x9E3779B9u
#define PHILOX_W1 0xBB67AE85u

static inline void mulhilo(uint32_t a, uint32_t b, uint32_t *hi, uint32_t *lo)
{
	uint64_t p = (uint64_t)a * b;
	*hi = (uint32_t)(p >> 32);
	*lo = (uint32_t)p;
}

void fc_philox4x32(const uint32_t ctr[4], const uint32_t key[2],
                   uint32_t out[4])
{
	uint32_t c0 = ctr[0], c1 = ctr[1], c2 = ctr[2], c3 = ctr[3];
	uint32_t k0 = key[0], k1 = key[1];
	for (int r = 0; r < 10; r++) {
		uint32_t hi0, lo0, hi1, lo1;
		mulhilo(PHILOX_M0, c0, &hi0, &lo0);
		mulhilo(PHILOX_M1, c2, &hi1, &lo1);
		uint32_t n0 = hi1 ^ c1 ^ k0, n2 = hi0 ^ c3 ^ k1;
		c0 = n0;
		c1 = lo1;
		c2 = n2;
		c3 = lo0;
		k0 += PHILOX_W0;
		k1 += PHILOX_W1;
	}
	out[0] = c0;
	out[1] = c1;
	out[2] = c2;
	out[3] = c3;
}

void fc_rng_init(fc_rng *r, uint64_t seed, uint64_t stream)
{
	r->seed = seed;
	r->stream = stream;
	r->counter = 0;
	r->nbuf = 0;
	r->have_gauss = 0;
	r->gauss = 0;
}

static void refill(fc_rng *r)
{
	uint32_t ctr[4] = {(uint32_t)r->counter, (uint32_t)(r->counter >> 32),
	                   (uint32_t)r->stream, (uint32_t)(r->stream >> 32)};
	uint32_t key[2] = {(uint32_t)r->seed, (uint32_t)(r->seed >> 32)};
	fc_philox4x32(ctr, key, r->buf);
	r->counter++;
	r->nbuf = 4;
}

uint32_t fc_rng_u32(fc_rng *r)
{
	if (r->nbuf == 0)
		refill(r);
	return r->buf[4 - r->nbuf--];
}

uint64_t fc_rng_u64(fc_rng *r)
{
	uint64_t hi = fc_rng_u32(r);
	return (hi << 32) | fc_rng_u32(r);
}

double fc_rng_uniform(fc_rng *r)
{
	return (double)(fc_rng_u64(r) >> 11) * 0x1.0p-53;
}

double fc_rng_uniform_pos(fc_rng *r)
{
	return ((double)(fc_rng_u64(r) >> 12) + 0.5) * 0x1.0p-52;
}

double fc_rng_normal(fc_rng *r)
{
	/* Box-Muller; the second deviate is kept for the next call. */
	if (r->have_gauss) {
		r->have_gauss = 0;
		return r->gauss;
	}
	double u1 = fc_rng_uniform_pos(r), u2 = fc_rng_uniform(r);
	double rad = sqrt(-2.0 * log(u1)), a = 2.0 * FC_PI * u2;
	r->gauss = rad * sin(a);
	r->have_gauss = 1;
	return rad * cos(a);
}

uint64_t fc_rng_below(fc_rng *r, uint64_t n)
{
	/* Rejection on the top of the range removes modulo bias. */
	uint64_t lim = UINT64_MAX - UINT64_MAX % n;
	uint64_t x;
	do
		x = fc_rng_u64(r);
	while (x >= lim);
	return x % n;
}
