/* share.h — the shipped scenarios and campaigns found by name
 * (docs/install.md): `swarmdock run hexagon-assembly` runs
 * share/swarmdock/scenarios/hexagon-assembly.yaml of the installation when
 * the current directory has no such file.  The share directory is found
 * from the executable, SHARE_REL_DIR beside its bin/ (relocatable: a
 * DESTDIR or `dpkg -x` tree works as installed; in the build tree,
 * build/share/swarmdock links to the sources' folders).
 */
#ifndef SHARE_H
#define SHARE_H

#include <stddef.h>

#define SHARE_ERR_LEN 512

#define SHARE_ERRNO_MAP(X)                                                   \
  X(SHARE_OK, 0, "ok")                                                       \
  X(SHARE_EINVAL, -1, "invalid argument")                                    \
  X(SHARE_ENOTFOUND, -2, "no such file, nor a shipped one of that name")     \
  X(SHARE_ETOOLONG, -3, "path too long")

typedef enum share_err {
#define SHARE_ENUM_(name, val, str) name = (val),
  SHARE_ERRNO_MAP(SHARE_ENUM_)
#undef SHARE_ENUM_
} share_err;

const char *share_strerror(int err);

typedef struct share_params {
  const char *dir;  /* the share directory (share/swarmdock); NULL: from the executable */
  const char *kind; /* its folder: "scenarios" or "campaigns" */
  const char *what; /* for the error line: "scenario" or "campaign" */
} share_params;

/* The share directory of this executable into out: <exe dir>/SHARE_REL_DIR.
 * 0, or SHARE_ETOOLONG / SHARE_EINVAL (no /proc/self/exe). */
int share_dir(char *out, size_t len);

/* The file `arg` names, into out: arg itself when it is a file (or names a
 * folder: any path with a '/' is left to its loader); else, for a bare
 * name, NAME.yaml here, then DIR/KIND/NAME and DIR/KIND/NAME.yaml.  When
 * none exists: SHARE_ENOTFOUND and one line in err, "swarmdock: NAME: no
 * such file, nor a shipped scenario of that name in DIR/KIND (a, b, ...)". */
int share_resolve(const share_params *p, const char *arg, char *out, size_t len, char err[SHARE_ERR_LEN]);

#endif
