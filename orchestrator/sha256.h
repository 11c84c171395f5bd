/* sha256.h — SHA-256 (FIPS 180-4) of a byte string, for the provenance of a
 * run (summary.json's build.scenario_sha256: the same digest as
 * `sha256sum scenario.yaml`).  A small implementation of the standard
 * rather than a dependency on a crypto library for one hash; tested against
 * the FIPS 180-4 / NIST examples (tests/orchestrator). */
#ifndef SHA256_H
#define SHA256_H

#include <stddef.h>
#include <stdint.h>

#define SHA256_HEX_LEN 65 /* 64 hex digits and the terminator */

/* The digest of data[0..len) into out (32 bytes). */
void sha256(const void *data, size_t len, uint8_t out[32]);
/* The same as 64 lower-case hex digits. Returns hex. */
char *sha256_hex(const void *data, size_t len, char hex[SHA256_HEX_LEN]);

#endif
