/* share.c — the shipped scenarios and campaigns by name (share.h). */
#include "share.h"

#include <dirent.h>
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#ifndef SHARE_REL_DIR
#define SHARE_REL_DIR "../share/swarmdock"
#endif

const char *share_strerror(int err) {
  switch (err) {
#define SHARE_STR_(name, val, str) \
  case (val):                      \
    return (str);
    SHARE_ERRNO_MAP(SHARE_STR_)
#undef SHARE_STR_
  default:
    return "unknown share error";
  }
}

int share_dir(char *out, size_t len) {
  char self[PATH_MAX];
  const ssize_t n = readlink("/proc/self/exe", self, sizeof self - 1);
  if (n <= 0) return SHARE_EINVAL;
  self[n] = '\0';
  char *slash = strrchr(self, '/');
  if (!slash) return SHARE_EINVAL;
  *slash = '\0';
  char dir[PATH_MAX + sizeof SHARE_REL_DIR + 1], real[PATH_MAX];
  snprintf(dir, sizeof dir, "%s/%s", self, SHARE_REL_DIR);
  /* "/usr/bin/../share/swarmdock" as "/usr/share/swarmdock" (for the error
   * line), when it exists */
  const char *d = realpath(dir, real) ? real : dir;
  const int w = snprintf(out, len, "%s", d);
  return w < 0 || (size_t)w >= len ? SHARE_ETOOLONG : SHARE_OK;
}

static int is_file(const char *path) {
  struct stat st;
  return stat(path, &st) == 0 && S_ISREG(st.st_mode);
}

static int has_suffix(const char *s, const char *suf) {
  const size_t ls = strlen(s), lf = strlen(suf);
  return ls >= lf && !strcmp(s + ls - lf, suf);
}

static int by_name(const void *a, const void *b) { return strcmp(*(char *const *)a, *(char *const *)b); }

/* The names of the shipped files of a folder, sorted, into the error line. */
static void list_names(const char *folder, char *err, size_t at) {
  DIR *d = opendir(folder);
  if (!d) {
    snprintf(err + at, SHARE_ERR_LEN - at, " (no such folder)");
    return;
  }
  char *names[64];
  size_t n = 0;
  struct dirent *e;
  while ((e = readdir(d)) != NULL && n < 64)
    if (has_suffix(e->d_name, ".yaml") && (names[n] = strdup(e->d_name)) != NULL) {
      names[n][strlen(names[n]) - 5] = '\0';
      n++;
    }
  closedir(d);
  qsort(names, n, sizeof names[0], by_name);
  for (size_t i = 0; i < n; i++) {
    if (at < SHARE_ERR_LEN) {
      const int w = snprintf(err + at, SHARE_ERR_LEN - at, "%s%s", i ? ", " : " (", names[i]);
      if (w > 0) at += (size_t)w;
    }
    free(names[i]);
  }
  if (n && at < SHARE_ERR_LEN) snprintf(err + at, SHARE_ERR_LEN - at, ")");
}

int share_resolve(const share_params *p, const char *arg, char *out, size_t len, char err[SHARE_ERR_LEN]) {
  if (!p || !p->kind || !arg || !*arg || !out || !len || !err) return SHARE_EINVAL;
  err[0] = '\0';
  if (is_file(arg) || strchr(arg, '/')) {
    const int w = snprintf(out, len, "%s", arg);
    return w < 0 || (size_t)w >= len ? SHARE_ETOOLONG : SHARE_OK;
  }
  char dir[PATH_MAX];
  if (p->dir) snprintf(dir, sizeof dir, "%s", p->dir);
  else if (share_dir(dir, sizeof dir) != SHARE_OK) dir[0] = '\0';
  const int yaml = has_suffix(arg, ".yaml");
  char cand[3][PATH_MAX + 64];
  int nc = 0;
  if (!yaml) snprintf(cand[nc++], sizeof cand[0], "%s.yaml", arg);
  if (dir[0]) {
    snprintf(cand[nc++], sizeof cand[0], "%s/%s/%s", dir, p->kind, arg);
    if (!yaml) snprintf(cand[nc++], sizeof cand[0], "%s/%s/%s.yaml", dir, p->kind, arg);
  }
  for (int i = 0; i < nc; i++)
    if (is_file(cand[i])) {
      const int w = snprintf(out, len, "%s", cand[i]);
      return w < 0 || (size_t)w >= len ? SHARE_ETOOLONG : SHARE_OK;
    }
  char folder[PATH_MAX + 64];
  snprintf(folder, sizeof folder, "%s/%s", dir[0] ? dir : "(no share directory)", p->kind);
  const int w = snprintf(err, SHARE_ERR_LEN, "swarmdock: %s: no such file, nor a shipped %s of that name in %s", arg,
                         p->what ? p->what : "file", folder);
  if (w > 0 && (size_t)w < SHARE_ERR_LEN && dir[0]) list_names(folder, err, (size_t)w);
  return SHARE_ENOTFOUND;
}
