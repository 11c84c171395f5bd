/* scn_yaml.c — the typed YAML reader of the scenario parser (scn__yaml.h). */
#include "scn__yaml.h"

#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define SCN_YAML_MAX_FILE_BYTES (16u * 1024u * 1024u) /* scn_yaml_read_file refuses larger files */

/* ---- error lines ---------------------------------------------------------- */

/* The whole error is one line: control characters (a newline in the origin
 * or in a quoted key) become spaces. */
void scn_yaml_one_line(char *s) {
  for (; *s != '\0'; s++)
    if ((unsigned char)*s < 0x20 || *s == 0x7f) *s = ' ';
}

static void set_err(char *err, const char *origin, size_t line, const char *path,
                    const char *fmt, va_list ap) {
  int w = snprintf(err, SCN_ERR_LEN, "%s:%zu: %s: ", origin, line, path[0] != '\0' ? path : "(root)");
  if (w >= 0 && (size_t)w < SCN_ERR_LEN) vsnprintf(err + w, SCN_ERR_LEN - (size_t)w, fmt, ap);
  scn_yaml_one_line(err);
}

scn_err scn_yaml_fail(scn_yaml *y, size_t line, const char *path, const char *fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  set_err(y->err, y->origin, line, path, fmt, ap);
  va_end(ap);
  return SCN_ESCHEMA;
}

size_t scn_yaml_line(const yaml_node_t *n) { return n->start_mark.line + 1; }

yaml_node_t *scn_yaml_node(scn_yaml *y, yaml_node_item_t i) {
  return yaml_document_get_node(y->doc, i);
}

static bool is_quoted(const yaml_node_t *n) {
  return n->data.scalar.style != YAML_PLAIN_SCALAR_STYLE &&
         n->data.scalar.style != YAML_ANY_SCALAR_STYLE;
}

bool scn_yaml_scalar_is(const yaml_node_t *n, const char *s) {
  size_t len = strlen(s);
  return n->type == YAML_SCALAR_NODE && n->data.scalar.length == len &&
         memcmp(n->data.scalar.value, s, len) == 0;
}

static bool plain_is(const yaml_node_t *n, const char *s) {
  return scn_yaml_scalar_is(n, s) && !is_quoted(n);
}

bool scn_yaml_is_null(const yaml_node_t *n) {
  return n->type == YAML_SCALAR_NODE && !is_quoted(n) &&
         (n->data.scalar.length == 0 || plain_is(n, "~") || plain_is(n, "null") ||
          plain_is(n, "Null") || plain_is(n, "NULL"));
}

/* Copy at most max-1 bytes of scalar text, control bytes as '?', "..." when cut. */
static void show_text(char *out, size_t max, const unsigned char *t, size_t n) {
  size_t k = 0;
  size_t lim = max - 1;
  bool cut = false;
  if (n > lim) {
    n = lim > 3 ? lim - 3 : 0;
    cut = true;
  }
  for (size_t i = 0; i < n; i++) out[k++] = (t[i] < 0x20 || t[i] == 0x7f) ? '?' : (char)t[i];
  if (cut)
    for (int i = 0; i < 3 && k < lim; i++) out[k++] = '.';
  out[k] = '\0';
}

/* What a node is, for "got ...": a mapping, a sequence, null, or its text. */
void scn_yaml_describe(const yaml_node_t *n, char out[SCN_YAML_GOT_LEN]) {
  char t[SCN_YAML_SHOW_LEN];
  switch (n->type) {
  case YAML_MAPPING_NODE: snprintf(out, SCN_YAML_GOT_LEN, "a mapping"); return;
  case YAML_SEQUENCE_NODE: snprintf(out, SCN_YAML_GOT_LEN, "a sequence"); return;
  case YAML_SCALAR_NODE:
    if (scn_yaml_is_null(n)) {
      snprintf(out, SCN_YAML_GOT_LEN, "null");
      return;
    }
    show_text(t, sizeof t, n->data.scalar.value, n->data.scalar.length);
    if (is_quoted(n))
      snprintf(out, SCN_YAML_GOT_LEN, "\"%s\"", t);
    else
      snprintf(out, SCN_YAML_GOT_LEN, "%s", t);
    return;
  case YAML_NO_NODE: break;
  }
  snprintf(out, SCN_YAML_GOT_LEN, "nothing");
}

/* Paths longer than SCN_YAML_PATH_LEN are cut: the message stays one line. */
#if defined(__GNUC__)
__attribute__((format(printf, 2, 3)))
#endif
static void path_fmt(char out[SCN_YAML_PATH_LEN], const char *fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(out, SCN_YAML_PATH_LEN, fmt, ap);
  va_end(ap);
}

void scn_yaml_path_key(char out[SCN_YAML_PATH_LEN], const char *prefix, const char *key) {
  if (prefix[0] == '\0')
    path_fmt(out, "%s", key);
  else
    path_fmt(out, "%s.%s", prefix, key);
}

void scn_yaml_path_index(char out[SCN_YAML_PATH_LEN], const char *prefix, size_t i) {
  path_fmt(out, "%s[%zu]", prefix, i);
}

/* ---- mappings ------------------------------------------------------------- */

/* Check that `n` is a mapping whose keys are distinct scalars of `ks`, and
 * point vals[i] at the value of ks.keys[i] (NULL when absent). */
scn_err scn_yaml_keys(scn_yaml *y, const yaml_node_t *n, const char *path, const char *what,
                      const scn_yaml_keyset *ks, yaml_node_t **vals) {
  char got[SCN_YAML_GOT_LEN];
  if (n->type != YAML_MAPPING_NODE) return FAIL(y, n, path, "expected %s, got %s", what, GOT(n, got));
  for (size_t i = 0; i < ks->n; i++) vals[i] = NULL;
  for (yaml_node_pair_t *p = n->data.mapping.pairs.start; p < n->data.mapping.pairs.top; p++) {
    yaml_node_t *k = scn_yaml_node(y, p->key);
    yaml_node_t *v = scn_yaml_node(y, p->value);
    if (k == NULL || v == NULL) return FAIL(y, n, path, "malformed mapping");
    if (k->type != YAML_SCALAR_NODE) return FAIL(y, k, path, "expected a plain key, got %s", GOT(k, got));
    size_t j = 0;
    while (j < ks->n && !scn_yaml_scalar_is(k, ks->keys[j])) j++;
    char kp[SCN_YAML_PATH_LEN];
    if (j == ks->n) {
      char list[SCN_ERR_LEN];
      size_t off = 0;
      list[0] = '\0';
      for (size_t q = 0; q < ks->n_listed && off < sizeof list; q++) {
        int w = snprintf(list + off, sizeof list - off, "%s%s", q ? ", " : "", ks->keys[q]);
        if (w < 0) break;
        off += (size_t)w;
      }
      char kt[SCN_YAML_SHOW_LEN];
      show_text(kt, sizeof kt, k->data.scalar.value, k->data.scalar.length);
      scn_yaml_path_key(kp, path, kt);
      return FAIL(y, k, kp, "unknown key (expected one of %s)", list);
    }
    scn_yaml_path_key(kp, path, ks->keys[j]);
    if (vals[j] != NULL) return FAIL(y, k, kp, "duplicate key");
    vals[j] = v;
  }
  return SCN_OK;
}

scn_err scn_yaml_missing(scn_yaml *y, const yaml_node_t *map, const char *path, const char *key) {
  char kp[SCN_YAML_PATH_LEN];
  scn_yaml_path_key(kp, path, key);
  return FAIL(y, map, kp, "required key missing");
}

/* ---- scalars ------------------------------------------------------------- */

/* YAML 1.2 core-schema float or integer syntax (see the file comment). */
static bool number_syntax(const unsigned char *t, size_t n) {
  size_t i = 0, digits = 0;
  if (i < n && (t[i] == '+' || t[i] == '-')) i++;
  while (i < n && t[i] >= '0' && t[i] <= '9') i++, digits++;
  if (i < n && t[i] == '.') {
    i++;
    while (i < n && t[i] >= '0' && t[i] <= '9') i++, digits++;
  }
  if (digits == 0) return false;
  if (i < n && (t[i] == 'e' || t[i] == 'E')) {
    size_t ed = 0;
    i++;
    if (i < n && (t[i] == '+' || t[i] == '-')) i++;
    while (i < n && t[i] >= '0' && t[i] <= '9') i++, ed++;
    if (ed == 0) return false;
  }
  return i == n;
}

/* .inf, -.Inf, .NaN ...: YAML's spellings of non-finite numbers. */
static bool nonfinite_syntax(const unsigned char *t, size_t n) {
  static const char *const forms[] = {".inf", ".Inf", ".INF", ".nan", ".NaN", ".NAN"};
  size_t i = 0;
  if (n > 0 && (t[0] == '+' || t[0] == '-')) i = 1;
  for (size_t f = 0; f < sizeof forms / sizeof forms[0]; f++)
    if (n - i == 4 && memcmp(t + i, forms[f], 4) == 0) return true;
  return false;
}

static const char *num_expect(scn_yaml_range r) {
  switch (r) {
  case SCN_YAML_POS: return "a number > 0";
  case SCN_YAML_NONNEG: return "a number >= 0";
  case SCN_YAML_ANY: break;
  }
  return "a number";
}

scn_err scn_yaml_num(scn_yaml *y, const yaml_node_t *n, const char *path, scn_yaml_range r, double *out) {
  char got[SCN_YAML_GOT_LEN];
  const char *want = num_expect(r);
  if (n->type != YAML_SCALAR_NODE || is_quoted(n))
    return FAIL(y, n, path, "expected %s, got %s", want, GOT(n, got));
  const unsigned char *t = n->data.scalar.value;
  size_t len = n->data.scalar.length;
  if (nonfinite_syntax(t, len))
    return FAIL(y, n, path, "expected a finite number%s, got %s", want + strlen("a number"),
                GOT(n, got));
  if (!number_syntax(t, len)) return FAIL(y, n, path, "expected %s, got %s", want, GOT(n, got));
  char *buf = malloc(len + 1);
  if (buf == NULL) return SCN_ENOMEM;
  memcpy(buf, t, len);
  buf[len] = '\0';
  char *end = NULL;
  errno = 0;
  double v = strtod(buf, &end);
  bool whole = end == buf + len;
  free(buf);
  if (!whole) return FAIL(y, n, path, "expected %s, got %s", want, GOT(n, got));
  if (!isfinite(v)) return FAIL(y, n, path, "expected %s, got %s (out of range)", want, GOT(n, got));
  if ((r == SCN_YAML_POS && !(v > 0.0)) || (r == SCN_YAML_NONNEG && !(v >= 0.0)))
    return FAIL(y, n, path, "expected %s, got %s", want, GOT(n, got));
  *out = v == 0.0 ? 0.0 : v; /* -0 is 0: keeps emit/parse exact and output tidy */
  return SCN_OK;
}

/* An integer in [min, max]; `want` is the "expected ..." text. */
scn_err scn_yaml_uint(scn_yaml *y, const yaml_node_t *n, const char *path, uint64_t min, uint64_t max,
                      const char *want, uint64_t *out) {
  char got[SCN_YAML_GOT_LEN];
  if (n->type != YAML_SCALAR_NODE || is_quoted(n))
    return FAIL(y, n, path, "expected %s, got %s", want, GOT(n, got));
  const unsigned char *t = n->data.scalar.value;
  size_t len = n->data.scalar.length, i = 0;
  bool neg = false;
  if (i < len && (t[i] == '+' || t[i] == '-')) neg = t[i++] == '-';
  if (i == len) return FAIL(y, n, path, "expected %s, got %s", want, GOT(n, got));
  uint64_t v = 0;
  bool overflow = false;
  for (; i < len; i++) {
    if (t[i] < '0' || t[i] > '9') return FAIL(y, n, path, "expected %s, got %s", want, GOT(n, got));
    unsigned d = (unsigned)(t[i] - '0');
    if (v > (UINT64_MAX - d) / 10u)
      overflow = true;
    else
      v = v * 10u + d;
  }
  if (overflow) return FAIL(y, n, path, "expected %s, got %s (out of range)", want, GOT(n, got));
  if ((neg && v != 0) || v < min || v > max)
    return FAIL(y, n, path, "expected %s, got %s", want, GOT(n, got));
  *out = v;
  return SCN_OK;
}

scn_err scn_yaml_bool(scn_yaml *y, const yaml_node_t *n, const char *path, bool *out) {
  char got[SCN_YAML_GOT_LEN];
  if (plain_is(n, "true") || plain_is(n, "True") || plain_is(n, "TRUE")) {
    *out = true;
    return SCN_OK;
  }
  if (plain_is(n, "false") || plain_is(n, "False") || plain_is(n, "FALSE")) {
    *out = false;
    return SCN_OK;
  }
  return FAIL(y, n, path, "expected true or false, got %s", GOT(n, got));
}

/* One of `names` (plain or quoted); *out is its index. */
scn_err scn_yaml_enum(scn_yaml *y, const yaml_node_t *n, const char *path, const char *const *names,
                      size_t count, int *out) {
  char got[SCN_YAML_GOT_LEN];
  if (n->type == YAML_SCALAR_NODE)
    for (size_t i = 0; i < count; i++)
      if (scn_yaml_scalar_is(n, names[i])) {
        *out = (int)i;
        return SCN_OK;
      }
  char list[128];
  size_t off = 0;
  list[0] = '\0';
  for (size_t i = 0; i < count && off < sizeof list; i++) {
    int w = snprintf(list + off, sizeof list - off, "%s%s", i ? ", " : "", names[i]);
    if (w < 0) break;
    off += (size_t)w;
  }
  return FAIL(y, n, path, "expected one of %s, got %s", list, GOT(n, got));
}

/* A sequence of exactly `count` numbers. */
scn_err scn_yaml_vec(scn_yaml *y, const yaml_node_t *n, const char *path, size_t count, double *out) {
  char got[SCN_YAML_GOT_LEN];
  if (n->type != YAML_SEQUENCE_NODE)
    return FAIL(y, n, path, "expected a sequence of %zu numbers, got %s", count, GOT(n, got));
  size_t have = (size_t)(n->data.sequence.items.top - n->data.sequence.items.start);
  if (have != count)
    return FAIL(y, n, path, "expected a sequence of %zu numbers, got %zu", count, have);
  for (size_t i = 0; i < count; i++) {
    yaml_node_t *e = scn_yaml_node(y, n->data.sequence.items.start[i]);
    char ep[SCN_YAML_PATH_LEN];
    scn_yaml_path_index(ep, path, i);
    if (e == NULL) return FAIL(y, n, ep, "malformed sequence");
    scn_err r = scn_yaml_num(y, e, ep, SCN_YAML_ANY, &out[i]);
    if (r != SCN_OK) return r;
  }
  return SCN_OK;
}

size_t scn_yaml_seq_len(const yaml_node_t *n) {
  return (size_t)(n->data.sequence.items.top - n->data.sequence.items.start);
}

/* ---- documents ----------------------------------------------------------- */

/* libyaml's error as the error line; frees the parser. */
static scn_err yaml_error(scn_yaml_doc *d) {
  scn_err r;
  char *err = d->y.err;
  if (d->parser.error == YAML_MEMORY_ERROR) {
    snprintf(err, SCN_ERR_LEN, "%s:0: yaml: out of memory", d->y.origin);
    r = SCN_ENOMEM;
  } else {
    /* Reader errors (bad UTF-8, control characters) carry no mark. */
    size_t line = d->parser.error == YAML_READER_ERROR ? d->parser.mark.line + 1 : d->parser.problem_mark.line + 1;
    snprintf(err, SCN_ERR_LEN, "%s:%zu: yaml: %s", d->y.origin, line,
             d->parser.problem != NULL ? d->parser.problem : "syntax error");
    r = SCN_ESYNTAX;
  }
  scn_yaml_one_line(err);
  yaml_parser_delete(&d->parser);
  return r;
}

scn_err scn_yaml_open(scn_yaml_doc *d, const char *text, size_t len, const char *origin,
                      char err[SCN_ERR_LEN], yaml_node_t **root) {
  d->y.doc = &d->doc;
  d->y.origin = origin;
  d->y.err = err;
  *root = NULL;
  if (text == NULL) len = 0;
  if (!yaml_parser_initialize(&d->parser)) {
    snprintf(err, SCN_ERR_LEN, "%s:0: yaml: out of memory", origin);
    return SCN_ENOMEM;
  }
  yaml_parser_set_input_string(&d->parser, (const unsigned char *)(text != NULL ? text : ""), len);
  if (!yaml_parser_load(&d->parser, &d->doc)) return yaml_error(d);
  *root = yaml_document_get_root_node(&d->doc);
  return SCN_OK;
}

scn_err scn_yaml_close(scn_yaml_doc *d, scn_err r) {
  yaml_document_delete(&d->doc);
  if (r == SCN_OK) {
    /* Exactly one document: a second one (even `--- {}`) is refused. */
    yaml_document_t next;
    if (!yaml_parser_load(&d->parser, &next)) return yaml_error(d);
    if (yaml_document_get_root_node(&next) != NULL) {
      snprintf(d->y.err, SCN_ERR_LEN, "%s:%zu: yaml: expected a single document, found a second one",
               d->y.origin, next.start_mark.line + 1);
      scn_yaml_one_line(d->y.err);
      r = SCN_ESYNTAX;
    }
    yaml_document_delete(&next);
  }
  yaml_parser_delete(&d->parser);
  return r;
}

scn_err scn_yaml_read_file(const char *path, char **text, size_t *len_out, char err[SCN_ERR_LEN]) {
  *text = NULL;
  *len_out = 0;
  FILE *f = fopen(path, "rb");
  if (f == NULL) {
    snprintf(err, SCN_ERR_LEN, "%s:0: file: cannot read (%s)", path, strerror(errno));
    scn_yaml_one_line(err);
    return SCN_EIO;
  }
  size_t cap = 4096, len = 0;
  char *buf = malloc(cap);
  if (buf == NULL) {
    fclose(f);
    snprintf(err, SCN_ERR_LEN, "%s:0: file: out of memory", path);
    scn_yaml_one_line(err);
    return SCN_ENOMEM;
  }
  for (;;) {
    if (len == cap) {
      if (cap >= SCN_YAML_MAX_FILE_BYTES) {
        free(buf);
        fclose(f);
        snprintf(err, SCN_ERR_LEN, "%s:0: file: too large (more than %u bytes)", path, SCN_YAML_MAX_FILE_BYTES);
        scn_yaml_one_line(err);
        return SCN_EIO;
      }
      char *nb = realloc(buf, cap * 2);
      if (nb == NULL) {
        free(buf);
        fclose(f);
        snprintf(err, SCN_ERR_LEN, "%s:0: file: out of memory", path);
        scn_yaml_one_line(err);
        return SCN_ENOMEM;
      }
      buf = nb;
      cap *= 2;
    }
    size_t got = fread(buf + len, 1, cap - len, f);
    len += got;
    if (got == 0) break;
  }
  if (ferror(f)) {
    int e = errno;
    free(buf);
    fclose(f);
    snprintf(err, SCN_ERR_LEN, "%s:0: file: cannot read (%s)", path, strerror(e != 0 ? e : EIO));
    scn_yaml_one_line(err);
    return SCN_EIO;
  }
  fclose(f);
  *text = buf;
  *len_out = len;
  return SCN_OK;
}
