/* rundir.c — the run directory (rundir.h). */
#include "rundir.h"

#include <dirent.h>
#include <errno.h>
#include <limits.h>
#include <string.h>
#include <sys/stat.h>

const char *rundir_strerror(int err) {
  switch (err) {
#define RUNDIR_STR_(name, val, str) \
  case (val):                       \
    return (str);
    RUNDIR_ERRNO_MAP(RUNDIR_STR_)
#undef RUNDIR_STR_
  default:
    return "unknown run directory error";
  }
}

int rundir_mkdir_p(const char *path) {
  char tmp[PATH_MAX];
  if (snprintf(tmp, sizeof tmp, "%s", path) >= (int)sizeof tmp) return -ENAMETOOLONG;
  for (char *p = tmp + 1; *p; p++) {
    if (*p != '/') continue;
    *p = '\0';
    if (mkdir(tmp, 0777) != 0 && errno != EEXIST) return -errno;
    *p = '/';
  }
  if (mkdir(tmp, 0777) != 0 && errno != EEXIST) return -errno;
  return 0;
}

int rundir_has_entries(const char *path) {
  DIR *d = opendir(path);
  if (!d) return errno == ENOENT ? 0 : 1;
  struct dirent *e;
  int n = 0;
  while ((e = readdir(d)) != NULL)
    if (strcmp(e->d_name, ".") && strcmp(e->d_name, "..")) n++;
  closedir(d);
  return n > 0;
}

int rundir_make(const rundir_params *o, char *dir, size_t len, char err[RUNDIR_ERR_LEN]) {
  if (!o || !dir || !err || (!o->out && !o->name)) return RUNDIR_EINVAL;
  err[0] = '\0';
  if (o->out) {
    struct stat st;
    if (stat(o->out, &st) == 0 && !S_ISDIR(st.st_mode)) {
      snprintf(err, RUNDIR_ERR_LEN, "swarmdock: --out: %s exists and is not a directory", o->out);
      return RUNDIR_ENOTDIR;
    }
    if (!o->force && rundir_has_entries(o->out)) {
      snprintf(err, RUNDIR_ERR_LEN, "swarmdock: --out: %s is not empty (use --force to write into it)", o->out);
      return RUNDIR_ENOTEMPTY;
    }
    snprintf(dir, len, "%s", o->out);
  } else {
    /* the final mkdir claims the name, so parallel runs never share one */
    if (rundir_mkdir_p("runs") != 0) {
      snprintf(err, RUNDIR_ERR_LEN, "swarmdock: runs: cannot create (%s)", strerror(errno));
      return RUNDIR_EMKDIR;
    }
    snprintf(dir, len, "runs/%s-%llu", o->name, (unsigned long long)o->seed);
    for (int k = 1; mkdir(dir, 0777) != 0; k++) {
      if (errno != EEXIST) {
        snprintf(err, RUNDIR_ERR_LEN, "swarmdock: %s: cannot create (%s)", dir, strerror(errno));
        return RUNDIR_EMKDIR;
      }
      snprintf(dir, len, "runs/%s-%llu-%d", o->name, (unsigned long long)o->seed, k);
    }
  }
  char sub[PATH_MAX];
  int r = rundir_mkdir_p(dir);
  snprintf(sub, sizeof sub, "%s/telemetry", dir);
  if (r == 0) r = rundir_mkdir_p(sub);
  snprintf(sub, sizeof sub, "%s/plots", dir);
  if (r == 0) r = rundir_mkdir_p(sub);
  if (r != 0) {
    snprintf(err, RUNDIR_ERR_LEN, "swarmdock: --out: cannot create %s (%s)", dir, strerror(-r));
    return RUNDIR_EMKDIR;
  }
  return RUNDIR_OK;
}

int rundir_open(const char *dir, const char *yaml, FILE **log) {
  if (!dir || !log) return RUNDIR_EINVAL;
  char path[PATH_MAX];
  snprintf(path, sizeof path, "%s/log.txt", dir);
  FILE *lg = fopen(path, "w");
  snprintf(path, sizeof path, "%s/scenario.yaml", dir);
  FILE *fy = fopen(path, "w");
  int ok = lg && yaml && fy && fputs(yaml, fy) >= 0;
  if (fy) { /* closed either way; errno stays that of the first failure */
    const int first = errno;
    if (fclose(fy) != 0) ok = 0;
    else if (!ok) errno = first;
  }
  if (!ok) {
    const int saved = errno;
    if (lg) fclose(lg);
    errno = saved;
    *log = NULL;
    return RUNDIR_EWRITE;
  }
  setvbuf(lg, NULL, _IOLBF, 0);
  *log = lg;
  return RUNDIR_OK;
}
