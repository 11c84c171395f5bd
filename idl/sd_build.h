/* sd_build.h — which build this process is: the project version, the git
 * commit and whether the tree was modified, the IDL's SCHEMA_VERSION, the
 * build type and compiler, and the versions of the libraries it was built
 * against (docs/architecture.md, "Builds").  One table of facts serves
 * `--version`, the build identity every process reports at the join, and
 * the `build` block of summary.json.  No DDS here; no state but constants.
 */
#ifndef SD_BUILD_H
#define SD_BUILD_H

#include <stddef.h>
#include <stdio.h>

#ifdef __cplusplus
extern "C" {
#endif

/* The facts in their fixed order; keys are [a-z_]+, values printable ASCII
 * without spaces (a compiler's "GNU 12.2.0" is written "GNU-12.2.0"). */
typedef enum sd_build_key {
  SD_BUILD_VERSION = 0, /* project(VERSION) of CMakeLists.txt, e.g. 0.1.0 */
  SD_BUILD_COMMIT,      /* the git commit (40 hex digits), "unknown" without one */
  SD_BUILD_MODIFIED,    /* "no", "yes" (tracked files differed from the commit), "unknown" */
  SD_BUILD_DIFF,        /* 12 hex digits of the SHA-256 of `git diff HEAD` when modified, "-" else */
  SD_BUILD_SCHEMA,      /* SCHEMA_VERSION of idl/swarm.idl */
  SD_BUILD_TYPE,        /* CMAKE_BUILD_TYPE: Release, Debug, RelWithDebInfo, ... */
  SD_BUILD_COMPILER,    /* the C and C++ compilers, e.g. GNU-12.2.0 */
  SD_BUILD_FLAGS,       /* 12 hex digits of the SHA-256 of sd_build_flags_text() */
  SD_BUILD_CYCLONEDDS,  /* Cyclone DDS, e.g. 0.10.2 */
  SD_BUILD_BULLET,      /* Bullet, e.g. 3.24 */
  SD_BUILD_BULLET_PRECISION, /* "double" (bullet-float64) or "single" */
  SD_BUILD_EIGEN,       /* Eigen, e.g. 3.4.0 */
  SD_BUILD_OCTOMAP,     /* OctoMap, e.g. 1.9.7 */
  SD_BUILD_LIBYAML,     /* libyaml, e.g. 0.2.5 */
  SD_BUILD_N_KEYS
} sd_build_key;

/* The key's name ("version", "commit", ..., "libyaml"); NULL out of range. */
const char *sd_build_key_name(sd_build_key k);
/* This build's value of k; "" out of range. */
const char *sd_build_value(sd_build_key k);

/* The compile flags a user may set, as text (not in the identity: its
 * hash, SD_BUILD_FLAGS, is): "C: -O3 -DNDEBUG | C++: -O3 -DNDEBUG |
 * sanitize: | fuzz: OFF". */
const char *sd_build_flags_text(void);

/* Room for a build identity: every key=value, space-separated; the wire's
 * bound (Command.build, idl/swarm.idl, string<511>). */
#define SD_BUILD_ID_LEN 512
/* This build's identity into out, "version=0.1.0 commit=... libyaml=0.2.5":
 * two processes are of one build exactly when their identities are equal.
 * Returns out. */
char *sd_build_id(char *out, size_t len);

/* Whether `other` (an identity as sd_build_id writes it) is this build: 1
 * same, 0 not.  When not, `why` gets what differs, "commit 6b5aaf3c1d2e vs
 * 1f2e3d4c5b6a, modified no vs yes" (the keys whose values differ, this
 * build's value first; long values cut to 12 characters), or "no build
 * identity" for an empty one. */
int sd_build_same(const char *other, char *why, size_t why_len);

/* `--version` of `program` on f: "PROGRAM VERSION" on the first line, then
 * one "key value" line per fact, then "flags_text" and the flags' text. */
void sd_build_print_version(FILE *f, const char *program);

#ifdef __cplusplus
}
#endif
#endif
