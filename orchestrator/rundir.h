/* rundir.h — the run directory (docs/outputs.md, "The run directory"):
 * chosen and created before anything runs, with its telemetry/ and plots/
 * folders, the resolved scenario.yaml and the line-buffered log.txt.
 *
 * Without --out the directory is runs/<name>-<seed>/, or with a numeric
 * suffix -1, -2, ... when taken; the final mkdir claims the name, so
 * parallel runs never share one.  An existing --out must be a directory,
 * and empty unless forced.
 */
#ifndef SD_RUNDIR_H
#define SD_RUNDIR_H

#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

#define RUNDIR_ERR_LEN 512 /* the one error line, with the path and the system's reason */

#define RUNDIR_ERRNO_MAP(X)                                           \
  X(RUNDIR_OK, 0, "ok")                                               \
  X(RUNDIR_EINVAL, -1, "invalid argument (null pointer)")             \
  X(RUNDIR_ENOTDIR, -2, "--out exists and is not a directory")        \
  X(RUNDIR_ENOTEMPTY, -3, "--out is not empty (and not forced)")      \
  X(RUNDIR_EMKDIR, -4, "cannot create the directory")                 \
  X(RUNDIR_EWRITE, -5, "cannot write the run directory")

typedef enum rundir_err {
#define RUNDIR_ENUM_(name, val, str) name = (val),
  RUNDIR_ERRNO_MAP(RUNDIR_ENUM_)
#undef RUNDIR_ENUM_
} rundir_err;

/* Text of a return code; "unknown run directory error" for anything else. */
const char *rundir_strerror(int err);

/* mkdir -p: 0 or -errno. */
int rundir_mkdir_p(const char *path);
/* 1 when path holds anything (or cannot be read), 0 when empty or absent. */
int rundir_has_entries(const char *path);

typedef struct rundir_params {
  const char *out;    /* --out, NULL: runs/<name>-<seed> */
  int force;          /* --force: write into a non-empty --out */
  const char *name;   /* the scenario's name */
  uint64_t seed;      /* the run's seed (after --seed) */
} rundir_params;

/* Choose and create the directory into dir[0..len) with telemetry/ and
 * plots/; on an error, err holds the line to print ("swarmdock: ..."). */
int rundir_make(const rundir_params *p, char *dir, size_t len, char err[RUNDIR_ERR_LEN]);

/* Open dir/log.txt (line-buffered) into *log and write yaml (NULL: the
 * scenario could not be emitted) to dir/scenario.yaml.  RUNDIR_EWRITE, with
 * errno set and *log NULL, when any of it fails. */
int rundir_open(const char *dir, const char *yaml, FILE **log);

#endif
