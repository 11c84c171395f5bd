/* sd_build.c — this build's facts (sd_build.h).  The git facts come from a
 * file generated at every build (cmake/sd_git.cmake), the others from
 * compile definitions the top CMakeLists.txt sets from what it found. */
#include "sd_build.h"

#include <string.h>

#include "swarm.h"

extern const char sd_build_git_commit[], sd_build_git_modified[], sd_build_git_diff[];

#define SD_STR_(x) #x
#define SD_STR(x) SD_STR_(x)

static const char *const key_names[SD_BUILD_N_KEYS] = {
  "version", "commit", "modified", "diff", "schema", "build_type", "compiler", "flags",
  "cyclonedds", "bullet", "bullet_precision", "eigen", "octomap", "libyaml",
};

const char *sd_build_key_name(sd_build_key k) {
  return (unsigned)k < SD_BUILD_N_KEYS ? key_names[k] : NULL;
}

const char *sd_build_value(sd_build_key k) {
  switch (k) {
  case SD_BUILD_VERSION: return SD_BUILD_VERSION_STR;
  case SD_BUILD_COMMIT: return sd_build_git_commit;
  case SD_BUILD_MODIFIED: return sd_build_git_modified;
  case SD_BUILD_DIFF: return sd_build_git_diff[0] ? sd_build_git_diff : "-";
  case SD_BUILD_SCHEMA: return SD_STR(swarm_SCHEMA_VERSION);
  case SD_BUILD_TYPE: return SD_BUILD_TYPE_STR;
  case SD_BUILD_COMPILER: return SD_BUILD_COMPILER_STR;
  case SD_BUILD_FLAGS: return SD_BUILD_FLAGS_STR;
  case SD_BUILD_CYCLONEDDS: return SD_BUILD_CYCLONEDDS_STR;
  case SD_BUILD_BULLET: return SD_BUILD_BULLET_STR;
  case SD_BUILD_BULLET_PRECISION: return SD_BUILD_BULLET_PRECISION_STR;
  case SD_BUILD_EIGEN: return SD_BUILD_EIGEN_STR;
  case SD_BUILD_OCTOMAP: return SD_BUILD_OCTOMAP_STR;
  case SD_BUILD_LIBYAML: return SD_BUILD_LIBYAML_STR;
  case SD_BUILD_N_KEYS: break;
  }
  return "";
}

char *sd_build_id(char *out, size_t len) {
  size_t o = 0;
  if (len) out[0] = '\0';
  for (int k = 0; k < SD_BUILD_N_KEYS && len; k++) {
    const int w = snprintf(out + o, len - o, "%s%s=%s", k ? " " : "", key_names[k],
                           sd_build_value((sd_build_key)k));
    if (w < 0 || (size_t)w >= len - o) break; /* cut: still this build's constant text */
    o += (size_t)w;
  }
  return out;
}

/* The value of `key` in an identity: a pointer into it and its length, or
 * NULL. */
static const char *find(const char *id, const char *key, size_t *len) {
  const size_t kl = strlen(key);
  for (const char *p = id; p && *p;) {
    while (*p == ' ') p++;
    const char *end = strchr(p, ' ');
    const size_t n = end ? (size_t)(end - p) : strlen(p);
    if (n > kl && p[kl] == '=' && !strncmp(p, key, kl)) {
      *len = n - kl - 1;
      return p + kl + 1;
    }
    p = end;
  }
  return NULL;
}

int sd_build_same(const char *other, char *why, size_t why_len) {
  char mine[SD_BUILD_ID_LEN];
  sd_build_id(mine, sizeof mine);
  if (why_len) why[0] = '\0';
  if (other && !strcmp(other, mine)) return 1;
  if (!other || !*other) {
    if (why_len) snprintf(why, why_len, "no build identity");
    return 0;
  }
  size_t o = 0;
  for (int k = 0; k < SD_BUILD_N_KEYS; k++) {
    const char *v = sd_build_value((sd_build_key)k);
    size_t ol;
    const char *ov = find(other, key_names[k], &ol);
    if (ov && ol == strlen(v) && !strncmp(ov, v, ol)) continue;
    if (o < why_len) {
      const int w = ov ? snprintf(why + o, why_len - o, "%s%s %.12s vs %.*s", o ? ", " : "", key_names[k], v,
                                  (int)(ol < 12 ? ol : 12), ov)
                       : snprintf(why + o, why_len - o, "%s%s %.12s vs none", o ? ", " : "", key_names[k], v);
      if (w > 0) o += (size_t)w;
    }
  }
  if (o == 0 && why_len) snprintf(why, why_len, "identity '%.60s'", other); /* other keys, same facts */
  return 0;
}

const char *sd_build_flags_text(void) { return SD_BUILD_FLAGS_TEXT_STR; }

void sd_build_print_version(FILE *f, const char *program) {
  fprintf(f, "%s %s\n", program, sd_build_value(SD_BUILD_VERSION));
  for (int k = 1; k < SD_BUILD_N_KEYS; k++)
    fprintf(f, "%-17s %s\n", key_names[k], sd_build_value((sd_build_key)k));
  fprintf(f, "%-17s %s\n", "flags_text", sd_build_flags_text());
}
