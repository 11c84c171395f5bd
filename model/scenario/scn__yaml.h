/* scn__yaml.h — private to sd_scenario (two underscores: not part of its
 * API): a typed reader over libyaml's document API.  It knows YAML, key
 * paths and error lines, nothing of the scenario's sections.
 *
 * libyaml's document API (yaml_parser_load) gives a node graph in which every
 * node keeps its start mark, so each error names the line of the offending
 * node.  The caller's walk is driven by its schema, never by the input, so
 * deep or cyclic input (aliases resolve to shared nodes; `&a [*a]` is a
 * cycle) cannot make it recurse.  An error inside an aliased node names the
 * line of its anchor.
 *
 * Scalars follow the YAML 1.2 core schema, strictly: a number is a plain
 * (unquoted) scalar matching [-+]?(\.[0-9]+|[0-9]+(\.[0-9]*)?)([eE][-+]?[0-9]+)?
 * — no hex, no `1_000`, no `.inf`/`.nan`, no expressions such as pi/8; an
 * integer is [-+]?[0-9]+; a boolean is true|True|TRUE|false|False|FALSE; a
 * quoted scalar is always a string.
 *
 * Errors: every read that fails writes exactly one line
 * "ORIGIN:LINE: PATH: what was expected, got what" into the reader's err
 * (SCN_ERR_LEN bytes; PATH is the dotted key path, "(root)" when empty) and
 * returns SCN_ESCHEMA; SCN_ENOMEM comes back with err untouched.
 */
#ifndef SD_SCN__YAML_H
#define SD_SCN__YAML_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <yaml.h>

#include "scenario.h" /* scn_err, SCN_ERR_LEN */

#define SCN_YAML_PATH_LEN 192                 /* dotted key path in messages (longer: cut) */
#define SCN_YAML_SHOW_LEN 48                  /* scalar text quoted in messages */
#define SCN_YAML_GOT_LEN (SCN_YAML_SHOW_LEN + 8) /* a "got ..." description */

/* One document being read. */
typedef struct scn_yaml {
  yaml_document_t *doc;
  const char *origin; /* names the source in error lines */
  char *err;          /* SCN_ERR_LEN bytes */
} scn_yaml;

/* ---- documents ----------------------------------------------------------- */

typedef struct scn_yaml_doc {
  yaml_parser_t parser;
  yaml_document_t doc;
  scn_yaml y; /* points at doc */
} scn_yaml_doc;

/* Load the first document of text[len] (NULL: empty).  *root is its root
 * node, NULL for an empty document.  SCN_OK (then call scn_yaml_close),
 * SCN_ESYNTAX or SCN_ENOMEM with the error line written (nothing to close). */
scn_err scn_yaml_open(scn_yaml_doc *d, const char *text, size_t len, const char *origin,
                      char err[SCN_ERR_LEN], yaml_node_t **root);
/* Free the document; when r is SCN_OK, check that no second document
 * follows (SCN_ESYNTAX "expected a single document").  Returns r or that. */
scn_err scn_yaml_close(scn_yaml_doc *d, scn_err r);

/* Read a whole file (at most 16 MiB) into a malloc'd, unterminated buffer.
 * SCN_EIO "PATH:0: file: cannot read (...)" / "too large", SCN_ENOMEM. */
scn_err scn_yaml_read_file(const char *path, char **text, size_t *len, char err[SCN_ERR_LEN]);

/* ---- error lines --------------------------------------------------------- */

/* Control characters become spaces: the message stays one line. */
void scn_yaml_one_line(char *s);
/* Write "ORIGIN:line: path: <fmt>" and return SCN_ESCHEMA. */
#if defined(__GNUC__)
__attribute__((format(printf, 4, 5)))
#endif
scn_err scn_yaml_fail(scn_yaml *y, size_t line, const char *path, const char *fmt, ...);
/* 1-based source line of a node. */
size_t scn_yaml_line(const yaml_node_t *n);
#define SCN_YAML_FAIL(y, node, path, ...) scn_yaml_fail((y), scn_yaml_line(node), (path), __VA_ARGS__)

/* What a node is, for "got ...": a mapping, a sequence, null, or its text
 * (quoted when it was quoted, cut with "..." when long). */
void scn_yaml_describe(const yaml_node_t *n, char out[SCN_YAML_GOT_LEN]);
#define SCN_YAML_GOT(node, buf) (scn_yaml_describe((node), (buf)), (buf))

/* "prefix.key" ("key" when prefix is empty) and "prefix[i]". */
void scn_yaml_path_key(char out[SCN_YAML_PATH_LEN], const char *prefix, const char *key);
void scn_yaml_path_index(char out[SCN_YAML_PATH_LEN], const char *prefix, size_t i);

/* ---- nodes ---------------------------------------------------------------- */

yaml_node_t *scn_yaml_node(scn_yaml *y, yaml_node_item_t i);
/* A scalar whose text is s (plain or quoted). */
bool scn_yaml_scalar_is(const yaml_node_t *n, const char *s);
/* A plain empty, ~, null, Null or NULL scalar. */
bool scn_yaml_is_null(const yaml_node_t *n);
size_t scn_yaml_seq_len(const yaml_node_t *n); /* n a sequence */

/* The keys of a mapping. */
typedef struct scn_yaml_keyset {
  const char *const *keys; /* schema keys */
  size_t n;                /* how many */
  size_t n_listed;         /* the first n_listed are named in "unknown key" */
} scn_yaml_keyset;

/* Check that n is a mapping (else "expected <what>") whose keys are
 * distinct scalars of ks, and point vals[i] at the value of ks->keys[i]
 * (NULL when absent). */
scn_err scn_yaml_keys(scn_yaml *y, const yaml_node_t *n, const char *path, const char *what,
                      const scn_yaml_keyset *ks, yaml_node_t **vals);
/* "path.key: required key missing" at the mapping's line. */
scn_err scn_yaml_missing(scn_yaml *y, const yaml_node_t *map, const char *path, const char *key);

/* ---- typed scalars --------------------------------------------------------- */

typedef enum scn_yaml_range { SCN_YAML_ANY, SCN_YAML_POS, SCN_YAML_NONNEG } scn_yaml_range;

/* A finite number in range (-0 reads as 0). */
scn_err scn_yaml_num(scn_yaml *y, const yaml_node_t *n, const char *path, scn_yaml_range r, double *out);
/* An integer in [min, max]; want is the "expected ..." text. */
scn_err scn_yaml_uint(scn_yaml *y, const yaml_node_t *n, const char *path, uint64_t min, uint64_t max,
                      const char *want, uint64_t *out);
scn_err scn_yaml_bool(scn_yaml *y, const yaml_node_t *n, const char *path, bool *out);
/* One of names[count] (plain or quoted); *out is its index. */
scn_err scn_yaml_enum(scn_yaml *y, const yaml_node_t *n, const char *path, const char *const *names,
                      size_t count, int *out);
/* A sequence of exactly count numbers. */
scn_err scn_yaml_vec(scn_yaml *y, const yaml_node_t *n, const char *path, size_t count, double *out);

/* ---- shorthands of the module's readers ------------------------------------ */

#define FAIL SCN_YAML_FAIL
#define GOT SCN_YAML_GOT
/* kp = prefix.key */
#define SUB(kp, prefix, key) scn_yaml_path_key((kp), (prefix), (key))
/* Return the error of a read that failed. */
#define TRY(expr)                                                                                  \
  do {                                                                                             \
    scn_err try_r_ = (expr);                                                                       \
    if (try_r_ != SCN_OK) return try_r_;                                                           \
  } while (0)

#endif
