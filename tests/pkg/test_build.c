/* test_build — the build identity (idl/sd_build.h), the SHA-256 of the
 * run's provenance (orchestrator/sha256.h) and the shipped scenarios found
 * by name (orchestrator/share.h).
 *
 * The SHA-256 cases are the FIPS 180-4 examples (NIST's "abc", the
 * two-block 448- and 896-bit messages, a million 'a') and messages at the
 * padding's edges (55, 56 and 64 bytes) as Python's hashlib hashes them. */
#include <stdlib.h>
#include <sys/stat.h>
#include <unistd.h>

#include "sd_build.h"
#include "sd_test.h"
#include "sha256.h"
#include "share.h"
#include "swarm.h"

static int hash_is(const char *msg, size_t len, const char *want) {
  char hex[SHA256_HEX_LEN];
  sha256_hex(msg, len, hex);
  if (strcmp(hex, want)) fprintf(stderr, "sha256 of %zu bytes: %s, expected %s\n", len, hex, want);
  return !strcmp(hex, want);
}

static void sha256_fips_examples(void) {
  SD_CHECK(hash_is("", 0, "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855"));
  SD_CHECK(hash_is("abc", 3, "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad"));
  const char *m448 = "abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq";
  SD_CHECK(hash_is(m448, strlen(m448), "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1"));
  const char *m896 = "abcdefghbcdefghicdefghijdefghijkefghijklfghijklmghijklmnhijklmnoijklmnopjklmnopqklmnopqr"
                     "lmnopqrsmnopqrstnopqrstu";
  SD_CHECK(hash_is(m896, strlen(m896), "cf5b16a778af8380036ce59e7b0492370b249b11e8f07a51afac45037afee9d1"));
  char *mil = malloc(1000000);
  SD_CHECK(mil != NULL);
  if (!mil) return;
  memset(mil, 'a', 1000000);
  SD_CHECK(hash_is(mil, 1000000, "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0"));
  free(mil);
}

static void sha256_padding_edges(void) {
  char x[64];
  memset(x, 'x', sizeof x);
  SD_CHECK(hash_is(x, 55, "d5e285683cd4efc02d021a5c62014694958901005d6f71e89e0989fac77e4072"));
  SD_CHECK(hash_is(x, 56, "04c26261370ee7541549d16dee320c723e3fd14671e66a099afe0a377c16888e"));
  SD_CHECK(hash_is(x, 64, "7ce100971f64e7001e8fe5a51973ecdfe1ced42befe7ee8d5fd6219506b5393c"));
}

/* The identity holds every fact, key=value in the table's order, no value
 * empty or with a space, the schema the IDL's and the version CMake's. */
static void identity_has_every_fact(void) {
  char id[SD_BUILD_ID_LEN], want[64];
  sd_build_id(id, sizeof id);
  const char *p = id;
  for (int k = 0; k < SD_BUILD_N_KEYS; k++) {
    const char *key = sd_build_key_name((sd_build_key)k), *v = sd_build_value((sd_build_key)k);
    SD_CHECK(key != NULL && v[0] != '\0' && strchr(v, ' ') == NULL);
    snprintf(want, sizeof want, "%s%s=", k ? " " : "", key);
    SD_CHECK(!strncmp(p, want, strlen(want)));
    p += strlen(want);
    SD_CHECK(!strncmp(p, v, strlen(v)));
    p += strlen(v);
  }
  SD_CHECK(*p == '\0');
  SD_CHECK(sd_build_key_name(SD_BUILD_N_KEYS) == NULL);
  snprintf(want, sizeof want, "%d", (int)swarm_SCHEMA_VERSION);
  SD_CHECK(!strcmp(sd_build_value(SD_BUILD_SCHEMA), want));
  SD_CHECK(!strcmp(sd_build_value(SD_BUILD_VERSION), SD_TEST_PROJECT_VERSION));
  /* the wire carries it whole (Command.build, string<511>) */
  SD_CHECK(strlen(id) < SD_BUILD_ID_LEN - 1); /* not cut */
  SD_CHECK(SD_BUILD_ID_LEN == sizeof ((swarm_Command *)0)->build);
  /* flags: the first 12 hex digits of the SHA-256 of the flags' text */
  char hex[SHA256_HEX_LEN];
  sha256_hex(sd_build_flags_text(), strlen(sd_build_flags_text()), hex);
  SD_CHECK(strlen(sd_build_value(SD_BUILD_FLAGS)) == 12 && !strncmp(hex, sd_build_value(SD_BUILD_FLAGS), 12));
  SD_CHECK(strstr(sd_build_flags_text(), "C: ") == sd_build_flags_text());
  const char *m = sd_build_value(SD_BUILD_MODIFIED);
  SD_CHECK(!strcmp(m, "no") || !strcmp(m, "yes") || !strcmp(m, "unknown"));
  SD_CHECK(!strcmp(m, "yes") ? strlen(sd_build_value(SD_BUILD_DIFF)) == 12 : !strcmp(sd_build_value(SD_BUILD_DIFF), "-"));
}

/* Another build is told apart, with the facts that differ named. */
static void another_build_is_named(void) {
  char id[SD_BUILD_ID_LEN], other[SD_BUILD_ID_LEN + 64], why[1024];
  sd_build_id(id, sizeof id);
  SD_CHECK(sd_build_same(id, why, sizeof why) == 1 && why[0] == '\0');
  /* a different commit and modified flag: both named, this build's value first */
  snprintf(other, sizeof other, "version=%s commit=1f2e3d4c5b6a7980 modified=weird", sd_build_value(SD_BUILD_VERSION));
  SD_CHECK(sd_build_same(other, why, sizeof why) == 0);
  char want[128];
  snprintf(want, sizeof want, "commit %.12s vs 1f2e3d4c5b6a", sd_build_value(SD_BUILD_COMMIT));
  SD_CHECK(strstr(why, want) == why);
  snprintf(want, sizeof want, "modified %s vs weird", sd_build_value(SD_BUILD_MODIFIED));
  SD_CHECK(strstr(why, want) != NULL);
  SD_CHECK(strstr(why, "libyaml") != NULL && strstr(why, "vs none") != NULL); /* keys it lacks */
  SD_CHECK(strstr(why, "version") == NULL);                                   /* the same version */
  SD_CHECK(sd_build_same("", why, sizeof why) == 0 && !strcmp(why, "no build identity"));
  SD_CHECK(sd_build_same(NULL, why, sizeof why) == 0);
  /* one character more in one value is another build */
  snprintf(other, sizeof other, "%sx", id);
  SD_CHECK(sd_build_same(other, why, sizeof why) == 0 && strstr(why, "libyaml") != NULL);
}

static void touch(const char *path) {
  FILE *f = fopen(path, "w");
  SD_CHECK(f != NULL);
  if (f) fclose(f);
}

/* A bare name: NAME, NAME.yaml here, then DIR/KIND/NAME(.yaml); a path is
 * itself; a name found nowhere: the one line with the folder and its names. */
static void shipped_by_name(void) {
  char dir[] = "/tmp/sd-share-XXXXXX", path[512], out[1024], err[SHARE_ERR_LEN], cwd[512];
  SD_CHECK(mkdtemp(dir) != NULL && getcwd(cwd, sizeof cwd) != NULL);
  snprintf(path, sizeof path, "%s/scenarios", dir);
  SD_CHECK(mkdir(path, 0700) == 0);
  snprintf(path, sizeof path, "%s/scenarios/b-pair.yaml", dir);
  touch(path);
  snprintf(path, sizeof path, "%s/scenarios/a-ring.yaml", dir);
  touch(path);
  snprintf(path, sizeof path, "%s/here", dir);
  SD_CHECK(mkdir(path, 0700) == 0 && chdir(path) == 0);
  const share_params p = {.dir = dir, .kind = "scenarios", .what = "scenario"};
  char want[600];
  snprintf(want, sizeof want, "%s/scenarios/a-ring.yaml", dir);
  SD_CHECK(share_resolve(&p, "a-ring", out, sizeof out, err) == SHARE_OK && !strcmp(out, want));
  SD_CHECK(share_resolve(&p, "a-ring.yaml", out, sizeof out, err) == SHARE_OK && !strcmp(out, want));
  touch("a-ring.yaml"); /* a file here comes first */
  SD_CHECK(share_resolve(&p, "a-ring", out, sizeof out, err) == SHARE_OK && !strcmp(out, "a-ring.yaml"));
  SD_CHECK(share_resolve(&p, "x/a-ring", out, sizeof out, err) == SHARE_OK && !strcmp(out, "x/a-ring"));
  SD_CHECK(share_resolve(&p, "ring", out, sizeof out, err) == SHARE_ENOTFOUND);
  snprintf(want, sizeof want,
           "swarmdock: ring: no such file, nor a shipped scenario of that name in %s/scenarios (a-ring, b-pair)", dir);
  SD_CHECK(!strcmp(err, want));
  if (strcmp(err, want)) fprintf(stderr, "got  %s\nwant %s\n", err, want);
  SD_CHECK(share_resolve(&p, "", out, sizeof out, err) == SHARE_EINVAL);
  SD_CHECK(share_resolve(&p, "a-ring", out, 4, err) == SHARE_ETOOLONG);
  remove("a-ring.yaml");
  SD_CHECK(chdir(cwd) == 0);
  snprintf(path, sizeof path, "rm -rf '%s'", dir);
  SD_CHECK(system(path) == 0);
}

SD_TEST_MAIN(SD_CASE(sha256_fips_examples), SD_CASE(sha256_padding_edges), SD_CASE(identity_has_every_fact),
             SD_CASE(another_build_is_named), SD_CASE(shipped_by_name))
