/* jsonr.h — a small JSON reader: a whole text parsed into a flat array of
 * nodes, then looked up by key.  It reads what the orchestrator writes
 * (summary.json) for the campaign's tables; strict RFC 8259 syntax, depth
 * at most JSONR_MAX_DEPTH, no allocation after jsonr_parse.
 *
 *   jsonr j;
 *   if (jsonr_parse(&j, text, len) == JSONR_OK) {
 *     const jsonr_node *v = jsonr_get(&j, jsonr_root(&j), "reason");
 *     ...
 *     jsonr_free(&j);
 *   }
 */
#ifndef SD_JSONR_H
#define SD_JSONR_H

#include <stddef.h>

#define JSONR_MAX_DEPTH 64

#define JSONR_ERRNO_MAP(X)                                   \
  X(JSONR_OK, 0, "ok")                                       \
  X(JSONR_EINVAL, -1, "invalid argument (null pointer)")     \
  X(JSONR_ENOMEM, -2, "out of memory")                       \
  X(JSONR_ESYNTAX, -3, "not valid JSON")                     \
  X(JSONR_EDEPTH, -4, "nested too deeply")

typedef enum jsonr_err {
#define JSONR_ENUM_(name, val, str) name = (val),
  JSONR_ERRNO_MAP(JSONR_ENUM_)
#undef JSONR_ENUM_
} jsonr_err;

/* Text of a return code; "unknown JSON reader error" for anything else. */
const char *jsonr_strerror(int err);

typedef enum jsonr_type { JSONR_NULL, JSONR_FALSE, JSONR_TRUE, JSONR_NUMBER, JSONR_STRING, JSONR_ARRAY, JSONR_OBJECT } jsonr_type;

typedef struct jsonr_node {
  jsonr_type type;
  size_t start, len;  /* the value's text: a string without its quotes, escapes undecoded */
  size_t key;         /* an object member: index of its key's node (a string), else 0 */
  size_t next;        /* next sibling (member or element), 0 none */
  size_t child;       /* array / object: first element or member, 0 none */
  double num;         /* a number's value */
} jsonr_node;

typedef struct jsonr {
  const char *text;
  jsonr_node *n;      /* n[0] unused (0 means none); the root is n[1] */
  size_t count, cap;
} jsonr;

/* Parse text[0..len) (one value, surrounded by white space only). */
int jsonr_parse(jsonr *j, const char *text, size_t len);
void jsonr_free(jsonr *j);

const jsonr_node *jsonr_root(const jsonr *j);
/* The member `key` of an object (NULL when o is not an object or has none). */
const jsonr_node *jsonr_get(const jsonr *j, const jsonr_node *o, const char *key);
/* First element / member of an array or object, the next sibling; NULL at the end. */
const jsonr_node *jsonr_first(const jsonr *j, const jsonr_node *v);
const jsonr_node *jsonr_next(const jsonr *j, const jsonr_node *v);
/* A number's value, else fallback (null, absent, another type). */
double jsonr_num(const jsonr_node *v, double fallback);
/* 1 true, 0 false, fallback otherwise. */
int jsonr_bool(const jsonr_node *v, int fallback);
/* A string decoded into out[0..len) (cut, always terminated; \u escapes
 * beyond ASCII become '?'); "" when v is not a string.  Returns out. */
char *jsonr_str(const jsonr *j, const jsonr_node *v, char *out, size_t len);

#endif
