/* wdigest.h — the state digest's hash (docs/physics.md, "Determinism"):
 * FNV-1a 64 over raw bytes, the same as phys_digest's, so the world's
 * modules can chain theirs after it (plant_digest, eff_digest,
 * sample_digest).  Header only. */
#ifndef SD_WDIGEST_H
#define SD_WDIGEST_H

#include <stddef.h>
#include <stdint.h>
#include <string.h>

#define WDIGEST_PRIME UINT64_C(0x100000001b3) /* FNV-1a 64 prime */

static inline uint64_t wdigest_bytes(uint64_t h, const void *p, size_t n) {
  const unsigned char *c = (const unsigned char *)p;
  for (size_t i = 0; i < n; i++) {
    h ^= c[i];
    h *= WDIGEST_PRIME;
  }
  return h;
}

/* A double's raw bits (the digest is bit-exact, -0 differs from 0). */
static inline uint64_t wdigest_double(uint64_t h, double x) { return wdigest_bytes(h, &x, sizeof x); }

/* An integer as 8 little-endian bytes (the same on every host). */
static inline uint64_t wdigest_i64(uint64_t h, int64_t x) {
  unsigned char b[8];
  for (int i = 0; i < 8; i++) b[i] = (unsigned char)((uint64_t)x >> (8 * i));
  return wdigest_bytes(h, b, sizeof b);
}

#endif
