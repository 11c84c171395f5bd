/* test_scn_yaml.c — the scenario parser's typed YAML reader (scn__yaml.h) on
 * its own, without any scenario section.
 *
 * Truth: the YAML 1.2 core schema's spellings (what is a number, an integer,
 * a boolean, null), the reader's error-line contract "ORIGIN:LINE: PATH:
 * expected ..., got ..." with 1-based lines, and C's own reading of the
 * same decimal text (strtod literals in the source).
 */
#include "scn__yaml.h"
#include "sd_test.h"

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define ORIGIN "t.yaml"

/* One open document and the value of its root key `v`. */
typedef struct doc {
  scn_yaml_doc d;
  yaml_node_t *root, *v;
  char err[SCN_ERR_LEN];
  int open;
} doc;

static const char *const k_v[] = {"v"};
static const scn_yaml_keyset ks_v = {k_v, 1, 1};

static int open_doc(doc *o, const char *text) {
  memset(o, 0, sizeof *o);
  o->open = scn_yaml_open(&o->d, text, text ? strlen(text) : 0, ORIGIN, o->err, &o->root) == SCN_OK;
  SD_CHECK(o->open);
  if (!o->open) {
    fprintf(stderr, "open: %s\n", o->err);
    return 0;
  }
  if (o->root != NULL && o->root->type == YAML_MAPPING_NODE) {
    yaml_node_t *vals[1];
    if (scn_yaml_keys(&o->d.y, o->root, "", "a mapping", &ks_v, vals) == SCN_OK) o->v = vals[0];
  }
  return 1;
}

static void close_doc(doc *o) {
  if (o->open) scn_yaml_close(&o->d, SCN_ESCHEMA); /* no second-document check */
  o->open = 0;
}

static void check_err(const char *got, const char *want) {
  SD_CHECK(strcmp(got, want) == 0);
  if (strcmp(got, want) != 0) fprintf(stderr, "   got \"%s\"\nexpected \"%s\"\n", got, want);
}

/* ---- numbers ------------------------------------------------------------- */

static void num_ok(const char *text, scn_yaml_range r, double want) {
  char yaml[256];
  snprintf(yaml, sizeof yaml, "v: %s\n", text);
  doc o;
  if (!open_doc(&o, yaml)) return;
  double x = 12345.0;
  const scn_err rc = o.v ? scn_yaml_num(&o.d.y, o.v, "v", r, &x) : SCN_ESCHEMA;
  SD_CHECK(rc == SCN_OK && x == want && !signbit(x) == !signbit(want));
  if (rc != SCN_OK || x != want) fprintf(stderr, "%s: rc %d, %.17g (%s)\n", text, (int)rc, x, o.err);
  close_doc(&o);
}

static void num_bad(const char *text, scn_yaml_range r, const char *want) {
  char yaml[256];
  snprintf(yaml, sizeof yaml, "v: %s\n", text);
  doc o;
  if (!open_doc(&o, yaml)) return;
  double x = 12345.0;
  const scn_err rc = o.v ? scn_yaml_num(&o.d.y, o.v, "v", r, &x) : SCN_OK;
  SD_CHECK(rc == SCN_ESCHEMA && x == 12345.0); /* the output untouched on error */
  check_err(o.err, want);
  close_doc(&o);
}

static void yaml_numbers(void) {
  num_ok("1", SCN_YAML_ANY, 1.0);
  num_ok("-2.5", SCN_YAML_ANY, -2.5);
  num_ok("+3", SCN_YAML_ANY, 3.0);
  num_ok(".5", SCN_YAML_ANY, 0.5);
  num_ok("5.", SCN_YAML_ANY, 5.0);
  num_ok("1e3", SCN_YAML_ANY, 1000.0);
  num_ok("1E-2", SCN_YAML_ANY, 0.01);
  num_ok("-1.5e+2", SCN_YAML_ANY, -150.0);
  num_ok("0.30000000000000004", SCN_YAML_ANY, 0.30000000000000004);
  num_ok("2.2250738585072014e-308", SCN_YAML_ANY, 2.2250738585072014e-308);
  num_ok("-0", SCN_YAML_ANY, 0.0);     /* -0 reads as +0 */
  num_ok("-0.0", SCN_YAML_NONNEG, 0.0); /* and so is >= 0 */
  num_ok("1e-300", SCN_YAML_POS, 1e-300);
  /* not numbers in the core schema */
  num_bad("\"1\"", SCN_YAML_ANY, "t.yaml:1: v: expected a number, got \"1\"");
  num_bad("'2'", SCN_YAML_ANY, "t.yaml:1: v: expected a number, got \"2\"");
  num_bad("0x10", SCN_YAML_ANY, "t.yaml:1: v: expected a number, got 0x10");
  num_bad("1_000", SCN_YAML_ANY, "t.yaml:1: v: expected a number, got 1_000");
  num_bad("pi/8", SCN_YAML_ANY, "t.yaml:1: v: expected a number, got pi/8");
  num_bad("1e", SCN_YAML_ANY, "t.yaml:1: v: expected a number, got 1e");
  num_bad("e5", SCN_YAML_ANY, "t.yaml:1: v: expected a number, got e5");
  num_bad(".", SCN_YAML_ANY, "t.yaml:1: v: expected a number, got .");
  num_bad("--1", SCN_YAML_ANY, "t.yaml:1: v: expected a number, got --1");
  num_bad("1 2", SCN_YAML_ANY, "t.yaml:1: v: expected a number, got 1 2");
  /* non-finite */
  num_bad(".inf", SCN_YAML_ANY, "t.yaml:1: v: expected a finite number, got .inf");
  num_bad("-.Inf", SCN_YAML_POS, "t.yaml:1: v: expected a finite number > 0, got -.Inf");
  num_bad(".NaN", SCN_YAML_NONNEG, "t.yaml:1: v: expected a finite number >= 0, got .NaN");
  num_bad("1e400", SCN_YAML_ANY, "t.yaml:1: v: expected a number, got 1e400 (out of range)");
  /* ranges */
  num_bad("0", SCN_YAML_POS, "t.yaml:1: v: expected a number > 0, got 0");
  num_bad("-1e-300", SCN_YAML_NONNEG, "t.yaml:1: v: expected a number >= 0, got -1e-300");
  /* wrong node types */
  num_bad("[1]", SCN_YAML_ANY, "t.yaml:1: v: expected a number, got a sequence");
  num_bad("{a: 1}", SCN_YAML_ANY, "t.yaml:1: v: expected a number, got a mapping");
  num_bad("~", SCN_YAML_ANY, "t.yaml:1: v: expected a number, got null");
  num_bad("", SCN_YAML_ANY, "t.yaml:1: v: expected a number, got null");
  num_bad("\"\"", SCN_YAML_ANY, "t.yaml:1: v: expected a number, got \"\"");
}

/* ---- integers, booleans, enums -------------------------------------------- */

static void uint_case(const char *text, uint64_t min, uint64_t max, int ok, uint64_t want, const char *err) {
  char yaml[256];
  snprintf(yaml, sizeof yaml, "v: %s\n", text);
  doc o;
  if (!open_doc(&o, yaml)) return;
  uint64_t x = 777;
  const scn_err rc = o.v ? scn_yaml_uint(&o.d.y, o.v, "v", min, max, "an integer 1..10", &x) : SCN_ESCHEMA;
  if (ok) {
    SD_CHECK(rc == SCN_OK && x == want);
    if (rc != SCN_OK || x != want)
      fprintf(stderr, "%s: rc %d, %llu (%s)\n", text, (int)rc, (unsigned long long)x, o.err);
  } else {
    SD_CHECK(rc == SCN_ESCHEMA && x == 777);
    check_err(o.err, err);
  }
  close_doc(&o);
}

static void yaml_integers(void) {
  uint_case("5", 1, 10, 1, 5, NULL);
  uint_case("+7", 1, 10, 1, 7, NULL);
  uint_case("010", 1, 10, 1, 10, NULL); /* decimal, not octal */
  uint_case("-0", 0, 10, 1, 0, NULL);
  uint_case("18446744073709551615", 0, UINT64_MAX, 1, UINT64_MAX, NULL);
  uint_case("0", 1, 10, 0, 0, "t.yaml:1: v: expected an integer 1..10, got 0");
  uint_case("11", 1, 10, 0, 0, "t.yaml:1: v: expected an integer 1..10, got 11");
  uint_case("-1", 0, 10, 0, 0, "t.yaml:1: v: expected an integer 1..10, got -1");
  uint_case("1.0", 1, 10, 0, 0, "t.yaml:1: v: expected an integer 1..10, got 1.0");
  uint_case("1e1", 1, 10, 0, 0, "t.yaml:1: v: expected an integer 1..10, got 1e1");
  uint_case("+", 1, 10, 0, 0, "t.yaml:1: v: expected an integer 1..10, got +");
  uint_case("\"5\"", 1, 10, 0, 0, "t.yaml:1: v: expected an integer 1..10, got \"5\"");
  uint_case("18446744073709551616", 0, UINT64_MAX, 0, 0,
            "t.yaml:1: v: expected an integer 1..10, got 18446744073709551616 (out of range)");
  uint_case("[5]", 1, 10, 0, 0, "t.yaml:1: v: expected an integer 1..10, got a sequence");
}

static void bool_case(const char *text, int ok, int want, const char *err) {
  char yaml[256];
  snprintf(yaml, sizeof yaml, "v: %s\n", text);
  doc o;
  if (!open_doc(&o, yaml)) return;
  bool x = !want;
  const scn_err rc = o.v ? scn_yaml_bool(&o.d.y, o.v, "v", &x) : SCN_ESCHEMA;
  if (ok)
    SD_CHECK(rc == SCN_OK && x == (want != 0));
  else {
    SD_CHECK(rc == SCN_ESCHEMA);
    check_err(o.err, err);
  }
  close_doc(&o);
}

static void yaml_bools(void) {
  const char *const t[] = {"true", "True", "TRUE"}, *const f[] = {"false", "False", "FALSE"};
  for (int i = 0; i < 3; i++) {
    bool_case(t[i], 1, 1, NULL);
    bool_case(f[i], 1, 0, NULL);
  }
  /* YAML 1.1's words and quoted text are not booleans */
  bool_case("yes", 0, 0, "t.yaml:1: v: expected true or false, got yes");
  bool_case("on", 0, 0, "t.yaml:1: v: expected true or false, got on");
  bool_case("1", 0, 0, "t.yaml:1: v: expected true or false, got 1");
  bool_case("tRUE", 0, 0, "t.yaml:1: v: expected true or false, got tRUE");
  bool_case("\"true\"", 0, 0, "t.yaml:1: v: expected true or false, got \"true\"");
  bool_case("{}", 0, 0, "t.yaml:1: v: expected true or false, got a mapping");
}

static void yaml_enums(void) {
  static const char *const names[] = {"xy", "yz", "x-z"};
  static const struct {
    const char *text;
    int want; /* index, -1: refused */
    const char *err;
  } cases[] = {
      {"xy", 0, NULL},
      {"x-z", 2, NULL},
      {"\"yz\"", 1, NULL}, /* quoted is allowed: it is text */
      {"zx", -1, "t.yaml:1: v: expected one of xy, yz, x-z, got zx"},
      {"XY", -1, "t.yaml:1: v: expected one of xy, yz, x-z, got XY"},
      {"[xy]", -1, "t.yaml:1: v: expected one of xy, yz, x-z, got a sequence"},
      {"", -1, "t.yaml:1: v: expected one of xy, yz, x-z, got null"},
  };
  for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
    char yaml[128];
    snprintf(yaml, sizeof yaml, "v: %s\n", cases[i].text);
    doc o;
    if (!open_doc(&o, yaml)) continue;
    int x = 99;
    const scn_err rc = o.v ? scn_yaml_enum(&o.d.y, o.v, "v", names, 3, &x) : SCN_ESCHEMA;
    if (cases[i].want >= 0) {
      SD_CHECK(rc == SCN_OK && x == cases[i].want);
    } else {
      SD_CHECK(rc == SCN_ESCHEMA && x == 99);
      check_err(o.err, cases[i].err);
    }
    close_doc(&o);
  }
}

/* ---- vectors ---------------------------------------------------------------- */

static void yaml_vectors(void) {
  static const struct {
    const char *yaml, *err; /* err NULL: reads [1, -2, 3e-3] */
  } cases[] = {
      {"v: [1, -2, 3e-3]\n", NULL},
      {"v:\n  - 1\n  - -2\n  - 3e-3\n", NULL},
      {"v: [1, 2]\n", "t.yaml:1: v: expected a sequence of 3 numbers, got 2"},
      {"v: [1, 2, 3, 4]\n", "t.yaml:1: v: expected a sequence of 3 numbers, got 4"},
      {"v: 5\n", "t.yaml:1: v: expected a sequence of 3 numbers, got 5"},
      {"v: {a: 1}\n", "t.yaml:1: v: expected a sequence of 3 numbers, got a mapping"},
      {"v: [1, x, 3]\n", "t.yaml:1: v[1]: expected a number, got x"},
      /* the element's own line in a block sequence */
      {"# a comment\nv:\n  - 1\n  - 2\n  - \"3\"\n", "t.yaml:5: v[2]: expected a number, got \"3\""},
      {"v: [1, [2], 3]\n", "t.yaml:1: v[1]: expected a number, got a sequence"},
  };
  for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
    doc o;
    if (!open_doc(&o, cases[i].yaml)) continue;
    double x[3] = {7, 7, 7};
    const scn_err rc = o.v ? scn_yaml_vec(&o.d.y, o.v, "v", 3, x) : SCN_ESCHEMA;
    if (cases[i].err == NULL) {
      SD_CHECK(rc == SCN_OK && x[0] == 1.0 && x[1] == -2.0 && x[2] == 3e-3);
      SD_CHECK(scn_yaml_seq_len(o.v) == 3);
    } else {
      SD_CHECK(rc == SCN_ESCHEMA);
      check_err(o.err, cases[i].err);
    }
    close_doc(&o);
  }
}

/* ---- mappings ----------------------------------------------------------------- */

static const char *const k_abc[] = {"a", "b", "c"};

/* The mapping under root key `v`, read at path "m" with keys a, b, c. */
static scn_err read_abc(doc *o, const char *yaml, size_t n_listed, yaml_node_t *vals[3]) {
  if (!open_doc(o, yaml)) return SCN_ENOMEM;
  const scn_yaml_keyset ks = {k_abc, 3, n_listed};
  return o->v ? scn_yaml_keys(&o->d.y, o->v, "m", "a mapping {a, b, c}", &ks, vals) : SCN_ENOMEM;
}

static void yaml_keys(void) {
  doc o;
  yaml_node_t *vals[3];
  /* present, absent, in any order; flow or block */
  SD_CHECK(read_abc(&o, "v:\n  c: 3\n  a: 1\n", 3, vals) == SCN_OK);
  SD_CHECK(vals[0] && scn_yaml_scalar_is(vals[0], "1") && vals[1] == NULL && vals[2] &&
           scn_yaml_scalar_is(vals[2], "3"));
  SD_CHECK(scn_yaml_line(vals[2]) == 2 && scn_yaml_line(vals[0]) == 3);
  /* a required key: reported at the mapping's own line */
  SD_CHECK(scn_yaml_missing(&o.d.y, o.v, "m", "b") == SCN_ESCHEMA);
  check_err(o.err, "t.yaml:2: m.b: required key missing");
  close_doc(&o);

  SD_CHECK(read_abc(&o, "v: {a: 1, d: 4}\n", 3, vals) == SCN_ESCHEMA);
  check_err(o.err, "t.yaml:1: m.d: unknown key (expected one of a, b, c)");
  close_doc(&o);
  SD_CHECK(read_abc(&o, "v: {a: 1, d: 4}\n", 2, vals) == SCN_ESCHEMA); /* only the listed ones named */
  check_err(o.err, "t.yaml:1: m.d: unknown key (expected one of a, b)");
  close_doc(&o);
  /* a duplicate at the second one's line */
  SD_CHECK(read_abc(&o, "v:\n  a: 1\n  b: 2\n  a: 3\n", 3, vals) == SCN_ESCHEMA);
  check_err(o.err, "t.yaml:4: m.a: duplicate key");
  close_doc(&o);
  /* keys are text: a quoted key is the same key */
  SD_CHECK(read_abc(&o, "v: {a: 1, \"a\": 2}\n", 3, vals) == SCN_ESCHEMA);
  check_err(o.err, "t.yaml:1: m.a: duplicate key");
  close_doc(&o);
  SD_CHECK(read_abc(&o, "v:\n  ? [1, 2]\n  : 3\n", 3, vals) == SCN_ESCHEMA);
  check_err(o.err, "t.yaml:2: m: expected a plain key, got a sequence");
  close_doc(&o);
  SD_CHECK(read_abc(&o, "v: [a, b]\n", 3, vals) == SCN_ESCHEMA);
  check_err(o.err, "t.yaml:1: m: expected a mapping {a, b, c}, got a sequence");
  close_doc(&o);
  /* control characters in a key are shown as '?', the message stays one line */
  SD_CHECK(read_abc(&o, "v: {\"x\\ny\": 1}\n", 3, vals) == SCN_ESCHEMA);
  check_err(o.err, "t.yaml:1: m.x?y: unknown key (expected one of a, b, c)");
  close_doc(&o);
  /* the root's path is "(root)" */
  SD_CHECK(open_doc(&o, "w: 1\n"));
  SD_CHECK(o.v == NULL && strcmp(o.err, "t.yaml:1: w: unknown key (expected one of v)") == 0);
  SD_CHECK(scn_yaml_missing(&o.d.y, o.root, "", "v") == SCN_ESCHEMA);
  check_err(o.err, "t.yaml:1: v: required key missing");
  SD_CHECK(scn_yaml_fail(&o.d.y, 9, "", "%s %d", "custom", 42) == SCN_ESCHEMA);
  check_err(o.err, "t.yaml:9: (root): custom 42");
  close_doc(&o);
}

/* ---- lines, aliases, descriptions, paths -------------------------------------------- */

static void yaml_lines(void) {
  doc o;
  /* an error inside an aliased node names the line of its anchor */
  SD_CHECK(open_doc(&o, "a: &x zz\n\n\nv: *x\n"));
  /* the root has a key besides v: read v by hand */
  yaml_node_t *v = NULL;
  for (yaml_node_pair_t *p = o.root->data.mapping.pairs.start; p < o.root->data.mapping.pairs.top; p++)
    if (scn_yaml_scalar_is(scn_yaml_node(&o.d.y, p->key), "v")) v = scn_yaml_node(&o.d.y, p->value);
  double x = 0;
  SD_CHECK(v != NULL && scn_yaml_num(&o.d.y, v, "v", SCN_YAML_ANY, &x) == SCN_ESCHEMA);
  check_err(o.err, "t.yaml:1: v: expected a number, got zz");
  close_doc(&o);
  /* a node deep in a block document */
  SD_CHECK(open_doc(&o, "v:\n  a:\n    - 1\n    -\n      b: oops\n"));
  yaml_node_t *a = o.v ? scn_yaml_node(&o.d.y, o.v->data.mapping.pairs.start[0].value) : NULL;
  yaml_node_t *e = a ? scn_yaml_node(&o.d.y, a->data.sequence.items.start[1]) : NULL;
  yaml_node_t *b = e ? scn_yaml_node(&o.d.y, e->data.mapping.pairs.start[0].value) : NULL;
  SD_CHECK(b != NULL && scn_yaml_line(b) == 5);
  if (b) {
    SD_CHECK(scn_yaml_bool(&o.d.y, b, "v.a[1].b", (bool[1]){false}) == SCN_ESCHEMA);
    check_err(o.err, "t.yaml:5: v.a[1].b: expected true or false, got oops");
  }
  close_doc(&o);

  /* "got" text: long scalars cut with "...", control bytes as '?', quotes kept */
  char long_text[200], yaml[256], got[SCN_YAML_GOT_LEN];
  memset(long_text, 'q', 100);
  long_text[100] = '\0';
  snprintf(yaml, sizeof yaml, "v: %s\n", long_text);
  SD_CHECK(open_doc(&o, yaml));
  SD_CHECK(o.v != NULL);
  if (o.v) {
    scn_yaml_describe(o.v, got);
    SD_CHECK(strlen(got) == SCN_YAML_SHOW_LEN - 1 && strcmp(got + SCN_YAML_SHOW_LEN - 4, "...") == 0);
    SD_CHECK(strspn(got, "q") == SCN_YAML_SHOW_LEN - 4);
  }
  close_doc(&o);
  SD_CHECK(open_doc(&o, "v: \"a\\tb\"\n"));
  SD_CHECK(o.v != NULL);
  if (o.v) {
    scn_yaml_describe(o.v, got);
    check_err(got, "\"a?b\"");
  }
  close_doc(&o);
  SD_CHECK(open_doc(&o, "v: null\n"));
  SD_CHECK(o.v != NULL);
  if (o.v) {
    SD_CHECK(scn_yaml_is_null(o.v));
    scn_yaml_describe(o.v, got);
    check_err(got, "null");
  }
  close_doc(&o);
  SD_CHECK(open_doc(&o, "v: \"null\"\n")); /* quoted: text, not null */
  SD_CHECK(o.v != NULL);
  if (o.v) SD_CHECK(!scn_yaml_is_null(o.v));
  close_doc(&o);

  /* paths: key and index joined; a path too long is cut, not overrun */
  char p[SCN_YAML_PATH_LEN], q[SCN_YAML_PATH_LEN];
  scn_yaml_path_key(p, "", "tasks");
  scn_yaml_path_index(q, p, 12);
  scn_yaml_path_key(p, q, "capture");
  check_err(p, "tasks[12].capture");
  char big[400];
  memset(big, 'k', sizeof big - 1);
  big[sizeof big - 1] = '\0';
  scn_yaml_path_key(p, "m", big);
  SD_CHECK(strlen(p) == SCN_YAML_PATH_LEN - 1 && strncmp(p, "m.kkk", 5) == 0);
  char line[] = "a\nb\rc\x7f" "d";
  scn_yaml_one_line(line);
  check_err(line, "a b c d");
}

/* ---- documents and files -------------------------------------------------------- */

static void yaml_documents(void) {
  scn_yaml_doc d;
  yaml_node_t *root = (yaml_node_t *)&d; /* any non-NULL */
  char err[SCN_ERR_LEN];
  /* empty input: an empty document, no root */
  const char *const empty[] = {"", "# only a comment\n", NULL};
  for (int i = 0; i < 3; i++) {
    SD_CHECK(scn_yaml_open(&d, empty[i], empty[i] ? strlen(empty[i]) : 0, ORIGIN, err, &root) == SCN_OK);
    SD_CHECK(root == NULL);
    SD_CHECK(scn_yaml_close(&d, SCN_OK) == SCN_OK);
  }
  /* exactly one document */
  const char *two = "a: 1\nb: 2\n---\nc: 3\n";
  SD_CHECK(scn_yaml_open(&d, two, strlen(two), ORIGIN, err, &root) == SCN_OK && root != NULL);
  SD_CHECK(scn_yaml_close(&d, SCN_OK) == SCN_ESYNTAX);
  check_err(err, "t.yaml:3: yaml: expected a single document, found a second one");
  /* unless the caller already failed: then its error stands */
  SD_CHECK(scn_yaml_open(&d, two, strlen(two), ORIGIN, err, &root) == SCN_OK);
  strcpy(err, "kept");
  SD_CHECK(scn_yaml_close(&d, SCN_ESCHEMA) == SCN_ESCHEMA);
  check_err(err, "kept");
  const char *one = "a: 1\n---\n";
  SD_CHECK(scn_yaml_open(&d, one, strlen(one), ORIGIN, err, &root) == SCN_OK);
  SD_CHECK(scn_yaml_close(&d, SCN_OK) == SCN_ESYNTAX);
  /* syntax errors: libyaml's problem at its line */
  const char *bad = "a: 1\nb: [1, 2\nc: 3\n";
  SD_CHECK(scn_yaml_open(&d, bad, strlen(bad), ORIGIN, err, &root) == SCN_ESYNTAX);
  check_err(err, "t.yaml:3: yaml: did not find expected ',' or ']'");
  const char *alias = "a: *nothing\n";
  SD_CHECK(scn_yaml_open(&d, alias, strlen(alias), ORIGIN, err, &root) == SCN_ESYNTAX);
  check_err(err, "t.yaml:1: yaml: found undefined alias");
  /* the length bounds the text: what follows is not read */
  const char *cut = "a: 1\n---\nb: 2\n";
  SD_CHECK(scn_yaml_open(&d, cut, 5, ORIGIN, err, &root) == SCN_OK && root != NULL);
  SD_CHECK(scn_yaml_close(&d, SCN_OK) == SCN_OK);
}

static void yaml_files(void) {
  char *text = NULL, err[SCN_ERR_LEN];
  size_t len = 99;
  SD_CHECK(scn_yaml_read_file("no-such-dir/x.yaml", &text, &len, err) == SCN_EIO);
  SD_CHECK(text == NULL && len == 0);
  check_err(err, "no-such-dir/x.yaml:0: file: cannot read (No such file or directory)");
  SD_CHECK(scn_yaml_read_file(SCN_TEST_DATA_DIR, &text, &len, err) == SCN_EIO);
  check_err(err, SCN_TEST_DATA_DIR ":0: file: cannot read (Is a directory)");
  /* a file larger than the first buffer comes back whole */
  char path[] = "/tmp/test_scn_yaml_XXXXXX";
  FILE *f = NULL;
  int fd = mkstemp(path);
  SD_CHECK(fd >= 0 && (f = fdopen(fd, "w")) != NULL);
  if (f == NULL) return;
  size_t want = 0;
  for (int i = 0; i < 3000; i++) want += (size_t)fprintf(f, "k%d: %d\n", i, i);
  fclose(f);
  SD_CHECK(scn_yaml_read_file(path, &text, &len, err) == SCN_OK);
  SD_CHECK(text != NULL && len == want && len > 8192);
  if (text != NULL)
    SD_CHECK(memcmp(text, "k0: 0\nk1: 1\n", 12) == 0 && memcmp(text + len - 12, "k2999: 2999\n", 12) == 0);
  free(text);
  remove(path);
}

SD_TEST_MAIN(SD_CASE(yaml_numbers), SD_CASE(yaml_integers), SD_CASE(yaml_bools), SD_CASE(yaml_enums),
             SD_CASE(yaml_vectors), SD_CASE(yaml_keys), SD_CASE(yaml_lines), SD_CASE(yaml_documents),
             SD_CASE(yaml_files))
